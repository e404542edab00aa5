#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Issue 4's friction check with real simulations: the same slice simulated at a low and a high friction
# coefficient, each run through the whole chain (simulate → render → track → compare), and the report's
# θ difference (high μ side minus low μ side) must be positive for every seed: a larger μ, a steeper
# stagnation zone. Exits 1 when it is not. Too heavy for a unit test (≈ 8 min CPU per simulation).
#
# usage: bash tools/bench_friction_theta.sh [OUT_DIR] [SEED ...]      (defaults: /tmp/friction_theta, seeds 1 2)
# env:   MU_LOW (0.1), MU_HIGH (0.8), GRAINFLOW (the binary; default build/bin/grainflow, built if missing).
# Stages whose output exists are not redone, so an interrupted run continues where it stopped.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-/tmp/friction_theta}"
shift || true
if [ $# -gt 0 ]; then seeds=("$@"); else seeds=(1 2); fi
mu_low="${MU_LOW:-0.1}"
mu_high="${MU_HIGH:-0.8}"
gf="${GRAINFLOW:-$here/build/bin/grainflow}"
[ -x "$gf" ] || bash "$here/scripts/build.sh" >/dev/null
py=/usr/bin/python3  # Debian's interpreter: json is in its standard library
mkdir -p "$out"

# A 60 × 36 × 3 mm slice of 4,500 spheres (3 layers: the glass's friction acts on a third of them, not half
# as in a 2-layer slice), settled frictionless so that the bed is dense (packing.settle_friction), then a
# 15 mm punch pushed 6 mm at 15 mm/s (quasi-static: inertial number ~1e-2). The walls keep μ = 0.2 on both
# sides so that only the material's friction (ball–ball and ball–punch) differs.
scenario() {  # mu seed
  cat <<EOF
box:       { length_mm: 60, height_mm: 36, thickness_mm: 3 }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 3, speed_mm_s: 15, travel_mm: 6 }
particles: { diameter_mm: 1, count: 4500 }
time:      { step: 1.25e-3, settle_time: 1.0 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.5, settle_friction: 0 }
materials: { ball_ball: $1, ball_punch: $1, ball_wall: 0.2 }
output:    { every_steps: 50 }
run:       { seed: $2, threads: 1 }
EOF
}

# The paper's camera: 60 µm/px through the glass, punch stationary in the images.
cat > "$out/render.yaml" <<'EOF'
camera: { view: glass, pixel_size_mm: 0.06, field_of_view_mm: [56, 20], center_mm: [0, -8], frame: punch, fps: 0 }
render: { look: { noise: 0.015, vignetting: 0.15 } }
EOF
# θ per 1 mm of penetration (34 frames), stationary = moving less than the default fraction (0.05) of the punch's
# travel relative to it (the kinematics stage's stagnation block, docs/kinematics.md).
cat > "$out/compare.yaml" <<'EOF'
stagnation: { window_mm: 1.0 }
EOF

chain() {  # mu seed → $out/mu<mu>_seed<seed>/{sim.h5, run/}
  local dir="$out/mu${1}_seed${2}"
  mkdir -p "$dir"
  if [ ! -s "$dir/sim.done" ]; then
    scenario "$1" "$2" > "$dir/scenario.yaml"
    echo "simulate μ = $1, seed $2" >&2
    /usr/bin/time -f "%U" -o "$dir/sim.cpu_s" "$gf" simulate "$dir/scenario.yaml" -o "$dir/sim.h5" --quiet
    echo ok > "$dir/sim.done"
  fi
  if [ ! -s "$dir/run/tracks.h5" ]; then
    "$gf" render "$dir/sim.h5" -c "$out/render.yaml" -o "$dir/run" --quiet
    "$gf" track "$dir/run/frames" -c "$dir/run/track.yaml" -o "$dir/run/tracks.h5" --quiet
  fi
}

status=0
diffs=()
for seed in "${seeds[@]}"; do
  chain "$mu_low" "$seed"
  chain "$mu_high" "$seed"
  report="$out/report_seed$seed"
  "$gf" compare --experiment "$out/mu${mu_low}_seed$seed/run" --simulation "$out/mu${mu_high}_seed$seed/run" \
    -c "$out/compare.yaml" -o "$report" --quiet
  line=$("$py" - "$report/metrics.json" <<'EOF'
import json, sys
t = json.load(open(sys.argv[1]))["theta"]
fmt = lambda xs: " ".join("%.1f" % x if x is not None else "nan" for x in xs)
print("%s|θ low μ: %s|θ high μ: %s|differences: %s" % (t["mean_difference_deg"], fmt(t["experiment_deg"]),
      fmt(t["simulation_deg"]), fmt(t["difference_deg"])))
EOF
)
  mean="${line%%|*}"
  echo "seed $seed: mean θ difference (μ $mu_high − μ $mu_low) = $mean°; ${line#*|}" | tr '|' ';'
  diffs+=("$mean")
  if ! "$py" -c "import sys; sys.exit(0 if float('$mean') > 0 else 1)"; then status=1; fi
done
"$py" -c "import sys, statistics as s; d=[float(x) for x in sys.argv[1:]]; print('mean over %d seeds: %+.2f°' % (len(d), s.mean(d)))" "${diffs[@]}"
[ $status -eq 0 ] && echo "PASS: a larger μ gives a larger θ for every seed" || echo "FAIL: θ did not grow with μ for every seed"
exit $status
