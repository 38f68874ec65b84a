#!/usr/bin/env bash
# The three cases of issue 11 §2 (loose 864, dense 1372, the column's 100 spheres), each run
# through compare_lammps.sh for every build given, one build after the other, so that builds are
# compared side by side in one run. Prints each run's rates, ratio and mean contact stresses.
#
#   bench/rve/compare_builds.sh BUILD_A [BUILD_B ...]
#   STEPS=40000 bench/rve/compare_builds.sh build-main build    (passed on to compare_lammps.sh)
#
# The column's packing is prepared once with the last build (`talus prepare
# cases/collapse/column_2d.toml`, as PACKING=column does) and shared by all builds.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: bench/rve/compare_builds.sh BUILD_A [BUILD_B ...]" >&2; exit 2; }
here=$(dirname "$0")
work=$(mktemp -d "${TMPDIR:-/tmp}/talus_builds.XXXXXX")
trap 'rm -rf "$work"' EXIT
last="${!#}"
"$last/talus" prepare "$here/../../cases/collapse/column_2d.toml" --out "$work/column.h5" > /dev/null 2>&1
for case in "CELLS=6" "CELLS=7" "PACKING=$work/column.h5"; do
  for build in "$@"; do
    echo "#### ${case/$work\//} $build"
    env "$case" "$here/compare_lammps.sh" "$build" 2>&1 | grep -E "contact :|ratio|talus :|LAMMPS:|contacts|^isa"
  done
done
