#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Time to solution for settling a bed of N spheres under gravity over the same simulated time, grainflow's
# NSCD (rigid spheres, tools/bench_nscd_settle.cpp) beside LIGGGHTS' soft-sphere DEM (Debian `liggghts`,
# peers.md's setup), both from the same initial bed, one after the other in one run.
#
#   tools/bench_nscd_vs_liggghts.sh [N (20000)] [T (3)] [grainflow key=value ...]
#   env: BUILD (build) — the CMake build directory holding bin/bench_nscd_settle; KEEP=1 keeps the work dir.
#
# Both: d = 1, density 1, g = 10, μ = 0.4 for every pair, box with floor and four walls, open top (N ≤ 5,000:
# 20×20 d footprint, else 40×25 d), the packing of `bench_nscd_settle pack` (nscd make_packing, seed 11)
# written as a LIGGGHTS data file that both read.
# LIGGGHTS: Hertz–Mindlin with history, E = 1e7, ν = 0.3, restitution 0.1, dt = 1e-4, one process.
# grainflow: Moreau–Jean NSCD, tolerance 1e-4, at most 1,000 sweeps, one thread, by default h = 1.5e-2 and
# overlap_recovery 0.3 (extra key=value arguments of bench_nscd_settle run override them).
# Printed: CPU seconds of each (user + system), their ratio, and for both the final state: rms and max speed
# in √(g d), the force the floor and walls carry against the weight, the mean centre height; for grainflow
# also sweeps/step, ns per contact-iteration and the largest interpenetration over the run.
# "Settled" (checked at the end, both): 99 % of the spheres slower than 1e-2 √(g d) (a few rattlers rolling on
# the surface dominate rms and max speed, printed too) and the supports carry the weight within 1 %; for
# grainflow also the interpenetration below 1e-3 d over the whole run.
set -euo pipefail

N=${1:-20000}
T=${2:-3}
shift $(($# < 2 ? $# : 2))
OURS_OPTS=("h=1.5e-2" "recovery=0.3" "$@")
BUILD=${BUILD:-build}
SETTLE="$BUILD/bin/bench_nscd_settle"
[[ -x "$SETTLE" ]] || { echo "missing $SETTLE: cmake --build $BUILD --target bench_nscd_settle" >&2; exit 2; }

if ! command -v liggghts >/dev/null; then
  echo "installing Debian liggghts (benchmark only, not a project dependency)" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends liggghts >&2
fi

work=$(mktemp -d /tmp/nscd_vs_liggghts.XXXXXX)
[[ "${KEEP:-0}" == 1 ]] || trap 'rm -rf "$work"' EXIT
"$SETTLE" pack "$N" "$work/bed.data" > "$work/pack.txt"
box_x=$(awk '/xlo xhi/ {print $2}' "$work/bed.data")
box_z=$(awk '/zlo zhi/ {print $2}' "$work/bed.data")
steps=$(awk -v t="$T" 'BEGIN {printf "%d", t / 1e-4 + 0.5}')

cat > "$work/in.settle" <<EOF
# Bed of spheres d = 1, density 1 settling under g = 10 (grainflow's rescaled units), Hertz–Mindlin (peers.md).
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data $work/bed.data
neighbor 0.1 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 1e7
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.1
fix m4 all property/global coefficientFriction peratomtypepair 1 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-4
fix gravi all gravity 10 vector 0 -1 0
fix floor all wall/gran model hertz tangential history primitive type 1 yplane 0.0
fix wx0 all wall/gran model hertz tangential history primitive type 1 xplane 0.0
fix wx1 all wall/gran model hertz tangential history primitive type 1 xplane $box_x
fix wz0 all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix wz1 all wall/gran model hertz tangential history primitive type 1 zplane $box_z
fix integr all nve/sphere
variable speed atom sqrt(vx*vx+vy*vy+vz*vz)
compute vmax all reduce max v_speed
compute fsum all reduce sum fy
variable ycm equal xcm(all,y)
thermo_style custom step atoms ke c_vmax c_fsum v_ycm cpu
thermo_modify norm no lost ignore
thermo $((steps / 10))
dump final all custom $steps final.dump id vx vy vz
run $steps
EOF

cpu_of() {  # user + system seconds of a command, from GNU time's output file
  awk '{print $1 + $2}' "$1"
}

echo "LIGGGHTS: $N spheres, $steps steps of 1e-4 ($T time units) ..." >&2
( cd "$work" && /usr/bin/time -f "%U %S %e" -o time_liggghts.txt liggghts -in in.settle -log log.liggghts > out_liggghts.txt )
echo "grainflow: $N spheres, T = $T, ${OURS_OPTS[*]} ..." >&2
/usr/bin/time -f "%U %S %e" -o "$work/time_ours.txt" "$SETTLE" run "$work/bed.data" "$T" "${OURS_OPTS[@]}" > "$work/ours.txt"

lig_cpu=$(cpu_of "$work/time_liggghts.txt")
ours_cpu=$(cpu_of "$work/time_ours.txt")
# Last thermo row: step atoms ke vmax fsum ycm cpu.
read -r _ lig_atoms lig_ke lig_vmax lig_fsum lig_ycm _ < <(awk -v s="$steps" '$1 == s && NF == 7' "$work/out_liggghts.txt" | tail -1)
ours() { awk -v k="$1" '$1 == k {print $2}' "$work/ours.txt"; }
# LIGGGHTS' 99th-percentile speed from the last dump block (rows: id vx vy vz).
lig_p99=$(awk '/ITEM: ATOMS/ {block++; k = 0; next} block == 2 && NF == 4 {print sqrt($2*$2 + $3*$3 + $4*$4)}' \
  "$work/final.dump" | sort -g | sed -n "$((99 * N / 100 + 1))p")

awk -v n="$N" -v t="$T" -v lc="$lig_cpu" -v oc="$ours_cpu" -v lke="$lig_ke" -v lvm="$lig_vmax" -v lfs="$lig_fsum" \
    -v lycm="$lig_ycm" -v latoms="$lig_atoms" -v steps="$steps" -v lp99="$lig_p99" -v op99="$(ours p99_speed_sqrt_gd)" \
    -v orms="$(ours rms_speed_sqrt_gd)" -v ovm="$(ours max_speed_sqrt_gd)" -v ow="$(ours floor_plus_walls_over_weight)" \
    -v oycm="$(ours mean_y)" -v osw="$(ours sweeps_per_step)" -v ons="$(ours ns_per_contact_iteration)" \
    -v oov="$(ours max_overlap_d)" -v osteps="$(ours steps)" -v oh="$(ours h)" -v ocap="$(ours capped_steps)" \
    -v ofl="$(ours floor_force)" -v owe="$(ours weight)" -v opf="$(awk '/packing_fraction/ {print $2}' "$work/pack.txt")" \
    -v load="$(cut -d' ' -f1-3 /proc/loadavg)" -v opts="${OURS_OPTS[*]}" 'BEGIN {
  pi = 3.141592653589793; m = pi / 6; g = 10; vref = sqrt(g)
  weight = n * m * g
  lrms = sqrt(2 * lke / (n * m)) / vref
  # LIGGGHTS: Σ f_y over all spheres includes gravity; at rest the supports carry the weight: Σ f_y -> 0.
  lsup = 1 + lfs / weight
  printf "bed: %d spheres, bulk packing fraction %s, settled for %s time units; load average %s\n", n, opf, t, load
  printf "%-10s %8s %7s %10s %10s %10s %11s %11s %8s\n", "code", "CPU s", "steps", "p99 v/√gd", "rms v/√gd", "max v/√gd", "supports/W", "mean y (d)", "settled"
  lset = (lp99 / vref < 1e-2 && lsup > 0.99 && lsup < 1.01 && latoms == n) ? "yes" : "NO"
  oset = (op99 < 1e-2 && ow > 0.99 && ow < 1.01 && oov < 1e-3) ? "yes" : "NO"
  printf "%-10s %8.1f %7d %10.2e %10.2e %10.2e %11.5f %11.4f %8s\n", "LIGGGHTS", lc, steps, lp99 / vref, lrms, lvm / vref, lsup, lycm, lset
  printf "%-10s %8.1f %7d %10.2e %10.2e %10.2e %11.5f %11.4f %8s\n", "grainflow", oc, osteps, op99, orms, ovm, ow, oycm, oset
  printf "CPU ratio grainflow / LIGGGHTS: %.3f\n", oc / lc
  printf "grainflow (%s): h %s, %.1f sweeps/step (%d steps at the 1,000 cap), %.1f ns per contact-iteration, max overlap %.2e d, floor %.5f W\n", opts, oh, osw, ocap, ons, oov, ofl / owe
}'
