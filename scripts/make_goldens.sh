#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates the golden outputs in data_samples/golden/ from the experiment sample, with one thread:
#   tracks.csv  = grainflow track  data_samples/experiment/frames -c data_samples/golden/track.yaml
#   fields.csv  = grainflow kinematics data_samples/golden/tracks.csv -c data_samples/golden/kinematics.yaml
#   kinematics_summary.txt = its summary line (θ per window to 0.1°)
# tests/tracking/test_golden.cpp and tests/kinematics/test_golden.cpp hold the library to them. Run it only
# when a change of results is intended, and say in the commit why the numbers moved.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${GRAINFLOW_BIN:-$here/build/bin/grainflow}"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
g="$here/data_samples/golden"
"$bin" track "$here/data_samples/experiment/frames" -c "$g/track.yaml" \
  -o "$tmp/tracks.h5" --csv "$g/tracks.csv" --threads 1 --quiet
"$bin" kinematics "$g/tracks.csv" -c "$g/kinematics.yaml" -o "$tmp/fields.h5" --csv "$g/fields.csv" \
  --threads 1 --quiet | sed 's/ -> .*$//' > "$g/kinematics_summary.txt"
wc -l "$g/tracks.csv" "$g/fields.csv"
