#!/usr/bin/env bash
# Stability suite, long versions (issue 6 §3; the quick ones are tests/dem/test_stability.cpp).
# Runs `talus rve` on the seed scenes with --set overrides and checks the invariants
# from the outputs with scripts/stability_check.py. Prints a PASS/FAIL table with
# figures; exits non-zero on any failure.
#   scripts/stability_suite.sh BUILD_DIR [OUT_DIR]       (OUT_DIR default out/stability)
#   CASES="shear_500_g100 thin_box" scripts/stability_suite.sh build   (a subset)
# Rates: 40x the seed's 0.5 1/s (20 1/s; 864 spheres: 20x, 10 1/s) with 4x (γ = 100) or
# 8x (γ = 10⁴) its step; see README "Stability suite" for what it means.
set -euo pipefail
build=${1:?usage: scripts/stability_suite.sh BUILD_DIR [OUT_DIR]}
out=${2:-out/stability}
here=$(cd "$(dirname "$0")/.." && pwd)
talus="$build/talus"
[ -x "$talus" ] || { echo "no $talus (build the talus target first)" >&2; exit 2; }
mkdir -p "$out"
shear='loading.velocity_gradient=[[0,0,20.0],[0,0,0],[0,0,0]]'
reverse='loading.velocity_gradient=[[0,0,-10.0],[0,0,0],[0,0,0]]'
# The 864 packing starts at rest in the lab: at 20 1/s its top layer meets the sliding
# images at 40 m/s and the overlap guard stops it (0.52 r); 10 1/s (20x the seed) runs.
shear864='loading.velocity_gradient=[[0,0,10.0],[0,0,0],[0,0,0]]'
quiet=(--set output.vtk=false --set output.checkpoint_every=0 --overwrite)

run() {  # name scene expected-exit args...
  local name=$1 scene=$2 expect=$3; shift 3
  local t0=$SECONDS rc=0
  "$talus" rve "$here/cases/rve/$scene.toml" --out "$out/$name" "$@" > "$out/$name.log" 2>&1 || rc=$?
  echo "$name exit $rc (expected $expect) wall $((SECONDS - t0)) s" | tee -a "$out/runs.txt"
  echo "$rc" > "$out/$name.exit"
}

all="shear_500_g100 shear_864_g100 dense_1372 dense_1372_fine polydisperse_3 reversal_864 high_rate_guard thin_box shear_864_g1e3 shear_500_g1e4"
touch "$out/runs.txt"
for c in ${CASES:-$all}; do
  case $c in
    shear_500_g100) run $c simple_shear_500 0 "${quiet[@]}" --set "$shear" --set loading.dt=1.5e-4 \
                      --set loading.duration=5 --set output.every=0.05 ;;
    shear_864_g100) run $c simple_shear_864 0 "${quiet[@]}" --set "$shear864" --set loading.dt=1.5e-4 \
                      --set loading.duration=10 --set output.every=0.1 ;;
    shear_500_g1e4) run $c simple_shear_500 0 "${quiet[@]}" --set "$shear" --set loading.dt=3e-4 \
                      --set loading.duration=500 --set output.every=0.5 ;;
    # γ = 10 at 10 1/s from rest in the lab, then (c kept across the restart) 20 1/s to γ = 10³
    # (shear_864_g1e3, in the default list) or 10⁴ (shear_864_g1e4: 1.4e9 particle-steps,
    # 17 min alone on a quiet core; it did not fit the loaded machine's budget).
    shear_864_g1e3|shear_864_g1e4)
                    end=50.5; [ $c = shear_864_g1e4 ] && end=500.5
                    run $c simple_shear_864 0 "${quiet[@]}" --set "$shear864" --set loading.dt=3e-4 \
                      --set loading.duration=1 --set output.every=0.5
                    local_rc=0
                    "$talus" rve "$here/cases/rve/simple_shear_864.toml" --restart "$out/$c/checkpoint.h5" \
                      --set output.vtk=false --set output.checkpoint_every=0 --set "$shear" --set loading.dt=3e-4 \
                      --set loading.duration=$end --set output.every=0.5 >> "$out/$c.log" 2>&1 || local_rc=$?
                    echo "$c restart exit $local_rc" | tee -a "$out/runs.txt"
                    [ "$local_rc" = 0 ] || echo "$local_rc" > "$out/$c.exit" ;;
    # Dense FCC 7³ at the seed rate with the largest step the start-up check accepts (0.0014 s < 0.00142 s).
    dense_1372)     run $c simple_shear_1372 0 "${quiet[@]}" --set loading.dt=1.4e-3 --set loading.duration=20 \
                      --set output.every=0.2 ;;
    # The same at a sixteenth of that step: where Verlet has converged on the start's impacts.
    dense_1372_fine) run $c simple_shear_1372 0 "${quiet[@]}" --set loading.dt=8.75e-5 --set loading.duration=20 \
                      --set output.every=0.2 ;;
    # Random polydisperse, diameters 0.1-0.3 m (ratio 3), 4x the seed's simple shear (at 20 1/s from
    # rest the images hit the 0.1 m spheres at 40 m/s: overlap guard at step 23).
    polydisperse_3) run $c complex_loading_463 0 "${quiet[@]}" --set packing.diameter_min=0.1 \
                      --set packing.diameter_max=0.3 --set packing.count=600 --set packing.box=2.0 \
                      --set 'loading.velocity_gradient=[[0,0,2.0],[0,0,0],[0,0,0]]' \
                      --set loading.dt=1e-4 --set loading.duration=20 --set output.every=0.1 ;;
    # γ = 20 forward, then the restart turns the shear around (c kept across the restart).
    reversal_864)   run $c simple_shear_864 0 "${quiet[@]}" --set "$shear864" --set loading.dt=1.5e-4 \
                      --set loading.duration=2 --set output.every=0.02
                    cp "$out/$c/stress.csv" "$out/$c/stress_forward.csv"
                    local_rc=0
                    "$talus" rve "$here/cases/rve/simple_shear_864.toml" --restart "$out/$c/checkpoint.h5" \
                      --set output.vtk=false --set output.checkpoint_every=0 --set "$reverse" --set loading.dt=1.5e-4 \
                      --set loading.duration=4 --set output.every=0.02 >> "$out/$c.log" 2>&1 || local_rc=$?
                    echo "$c restart exit $local_rc" | tee -a "$out/runs.txt"
                    [ "$local_rc" = 0 ] || echo "$local_rc" > "$out/$c.exit" ;;
    # 20x the γ = 100 rate at the same step: collisions unresolved, a guard must stop it (exit 3).
    high_rate_guard) run $c simple_shear_864 3 "${quiet[@]}" \
                      --set 'loading.velocity_gradient=[[0,0,400.0],[0,0,0],[0,0,0]]' --set loading.dt=1.5e-4 \
                      --set loading.duration=1 --set output.every=0.01 ;;
    # Isochoric compression of a dilute FCC (32 spheres): only the thin-box stop can end it (exit 3).
    thin_box)       run $c simple_shear_500 3 "${quiet[@]}" --set packing.cells=2 \
                      --set 'loading.velocity_gradient=[[0.5,0,0],[0,0.5,0],[0,0,-1.0]]' --set loading.duration=5 \
                      --set output.every=0.05 ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done
/usr/bin/python3 "$here/scripts/stability_check.py" "$out" ${CASES:-$all}
