#!/usr/bin/env bash
# Runs the seed 864-sphere simple shear (cases/rve/simple_shear_864.toml) for the
# same number of steps in talus (bench_rve) and in LAMMPS (`lmp`), back to back on
# the same packing, and prints both particle-step rates and their ratio.
#
#   bench/rve/compare_lammps.sh [BUILD_DIR]      (default: build)
#   STEPS=20000 WARMUP=0 bench/rve/compare_lammps.sh build
#   CELLS=7 bench/rve/compare_lammps.sh build     (the dense 1372 packing; 5 = loose 500)
#   PACKING=column bench/rve/compare_lammps.sh build  (the default column's prepared 100 spheres,
#       `talus prepare cases/collapse/column_2d.toml`, under the element test's first shear
#       dv_x/dy = 3 1/s at dt = 5e-6 s, advanced 20 steps per call as the coupled material does;
#       PACKING=FILE.h5 runs another prepared packing the same way)
#
# LAMMPS set-up (design.md, "Running the same RVE in LAMMPS"):
#   pair_style granular, hertz K = kn / sqrt(R_eff) (LAMMPS multiplies by the contact
#   radius sqrt(R_eff d)), tangential linear_history 2e6 0 0.3, damping velocity;
#   prism (triclinic) box, fix deform 1 xz erate 0.5 remap v flip yes, fix nve/sphere;
#   drag relative to the mean flow: fix langevin 0 0 (m/c) with temp/ramp as its temperature;
#   neigh_modify every 10 check no (LAMMPS would never rebuild a static lattice otherwise).
# Prepared packing (linear springs): hooke kn gamma_n, tangential linear_history kt 0 mu,
# damping velocity, limit_damping (talus clamps f_n >= 0); fix deform 1 xy erate 3; one atom
# type per sphere so that the Langevin drag, scaled per type, is the same c for every mass.
# Both codes run serially; LAMMPS's own "Loop time" of the timed run is used.
set -euo pipefail

build=${1:-build}
steps=${STEPS:-20000}
warmup=${WARMUP:-0}
cells=${CELLS:-6}
bench="$build/bench/rve/bench_rve"
[ -x "$bench" ] || { echo "compare_lammps: $bench not built (cmake --build $build --target bench_rve)" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/talus_vs_lammps.XXXXXX")
trap 'rm -rf "$work"' EXIT

packing=${PACKING:-}
if [ "$packing" = column ]; then
  packing="$work/packing_column.h5"
  echo "== talus prepare cases/collapse/column_2d.toml (the default column's packing, untimed)"
  "$build/talus" prepare "$(dirname "$0")/../../cases/collapse/column_2d.toml" --out "$packing" | tail -2
fi
if [ -n "$packing" ]; then
  echo "== talus: bench_rve --packing $packing --steps $steps --warmup $warmup"
  "$bench" --packing "$packing" --steps "$steps" --warmup "$warmup" --lammps-data "$work/rve.data" | tee "$work/talus.out"
else
  echo "== talus: bench_rve --steps $steps --warmup $warmup --cells $cells"
  "$bench" --steps "$steps" --warmup "$warmup" --cells "$cells" --lammps-data "$work/rve.data" | tee "$work/talus.out"
fi
talus_rate=$(awk '/^particle_steps_per_second/ {print $2}' "$work/talus.out")

lmp_exe=${LMP:-lmp}
if ! command -v "$lmp_exe" > /dev/null; then
  echo "== LAMMPS: '$lmp_exe' not installed; talus alone: $talus_rate particle-steps/s"
  exit 0
fi

if [ -n "$packing" ]; then
  # The material bench_rve printed (the packing's own): kn gamma_n kt mu c (SI).
  read -r kn gn kt mu cd <<< "$(awk '/^material/ {print $2, $3, $4, $5, $6}' "$work/talus.out")"
  read -r ly <<< "$(awk '/^box/ {print $3}' "$work/talus.out")"
  # Langevin F = -(m / (damp ratio_t)) v with damp = 1 s: ratio_t = m_t / c for the sphere of type t.
  scales=$(awk -v c="$cd" '/^Atoms/ {on = 1; next} on && NF == 7 {
    m = $4 * 4.0 / 3.0 * 3.141592653589793 * ($3 / 2)^3; printf " scale %d %.12g", $2, m / c }' "$work/rve.data")
  title="talus prepared packing: simple shear dv_x/dy = 3 1/s (the element test's first stage)"
  pair="hooke $kn $gn tangential linear_history $kt 0.0 $mu damping velocity limit_damping"
  skin=1.0e-4 dt=5.0e-6 deform="xy erate 3.0"
  ramp="vx $(awk -v l="$ly" 'BEGIN {printf "%.12g %.12g y %.12g %.12g", -1.5 * l, 1.5 * l, -0.5 * l, 0.5 * l}')"
  drag="1.0 12345$scales" thermo_style=""
else
  # Seed material: kn = 2e7 N/m^1.5, d = 0.2 m (R_eff = 0.05 m), rho = 2650, c = 20 N s/m.
  read -r K damp <<< "$(awk 'BEGIN { kn = 2.0e7; r = 0.1; reff = r * r / (2 * r);
    m = 2650 * 4.0 / 3.0 * 3.141592653589793 * r^3; printf "%.10g %.10g", kn / sqrt(reff), m / 20.0 }')"
  title="talus seed RVE: FCC $cells^3 cells, simple shear dv_x/dz = 0.5 1/s"
  pair="hertz $K 0.0 tangential linear_history 2.0e6 0.0 0.3 damping velocity"
  skin=0.02 dt=3.688e-5 deform="xz erate 0.5" ramp="vx -0.5 0.5 z -1 1"
  drag="$damp 12345" thermo_style="thermo_style    custom step time c_pc[1] c_pc[3] c_pc[5]"
fi
# One LAMMPS input for both cases; the lines above are what differs.
cat > "$work/in.rve" <<LMP
# $title
units           si
atom_style      sphere
dimension       3
boundary        p p p
comm_modify     vel yes
read_data       rve.data
pair_style      granular
pair_coeff      * * $pair
neighbor        $skin bin
neigh_modify    every 10 delay 0 check no
timestep        $dt
fix             integrate all nve/sphere
fix             shear all deform 1 $deform remap v flip yes
compute         stream all temp/ramp $ramp units box
fix             drag all langevin 0.0 0.0 $drag
fix_modify      drag temp stream
compute         pc all pressure stream pair
compute         pk all pressure stream ke
$thermo_style
thermo          5000
run             $warmup
# ave/time writes on multiples of its nfreq: count the timed steps from 0
reset_timestep  0
# mean over every timed step, as bench_rve does (LAMMPS pressure = -stress)
fix             mean all ave/time 1 $steps $steps c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] &
                c_pk[1] c_pk[2] c_pk[3] c_pk[4] c_pk[5] c_pk[6] file mean_stress.txt
run             $steps
LMP
echo "== LAMMPS: $("$lmp_exe" -h | sed -n 's/^Large-scale.*Simulator - //p' | head -1)"
(cd "$work" && "$lmp_exe" -in in.rve -log log.lammps -screen none)
loop=$(grep "^Loop time" "$work/log.lammps" | tail -1)
echo "LAMMPS: $loop"
lammps_seconds=$(awk '{print $4}' <<< "$loop")
lammps_atoms=$(awk '{print $(NF-1)}' <<< "$loop")
lammps_rate=$(awk -v s="$lammps_seconds" -v n="$lammps_atoms" -v k="$steps" 'BEGIN { printf "%.4g", n * k / s }')

echo "== mean stress over the timed steps, Pa, tension positive: xx yy zz xy xz yz"
echo "talus  contact : $(awk '/^mean_contact_stress/ {$1=""; print}' "$work/talus.out")"
echo "LAMMPS contact : $(awk '!/^#/ {printf " %.5g %.5g %.5g %.5g %.5g %.5g", -$2, -$3, -$4, -$5, -$6, -$7}' "$work/mean_stress.txt")"
echo "talus  Reynolds: $(awk '/^mean_reynolds_stress/ {$1=""; print}' "$work/talus.out")"
echo "LAMMPS Reynolds: $(awk '!/^#/ {printf " %.5g %.5g %.5g %.5g %.5g %.5g", -$8, -$9, -$10, -$11, -$12, -$13}' "$work/mean_stress.txt")"
echo "== same case, $steps steps, same machine, back to back"
printf "talus : %.4g particle-steps/s\n" "$talus_rate"
printf "LAMMPS: %.4g particle-steps/s\n" "$lammps_rate"
awk -v a="$talus_rate" -v b="$lammps_rate" 'BEGIN { printf "ratio talus/LAMMPS: %.2f\n", a / b }'
