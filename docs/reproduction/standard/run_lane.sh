#!/usr/bin/env bash
# Runs the given standard-study cases one after another; resumable (sim.h5 without .done → --restart).
set -u
cd "$(dirname "$0")/cases"
for c in "$@"; do
  [ -e "$c/.done" ] && continue
  opt=""; [ -e "$c/sim.h5" ] && opt="--restart"
  echo "$(date -u +%T) start $c $opt" >> ../lanes.log
  /usr/bin/time -v /work/runs/bin/grainflow simulate "$c/scenario.yaml" -o "$c/sim.h5" --quiet $opt > "$c/sim.log" 2>&1 && touch "$c/.done"
  echo "$(date -u +%T) end $c rc=$?" >> ../lanes.log
done
