#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole tracking job, grainflow against trackpy, side by side in one run (issue 11 point 7): on the
# 20-frame 2000x830 sequences of `bench_track_job --make` (8-bit PNG, 16-bit TIFF, MJPEG), alternately, in
# rounds: `grainflow track` on 1 and 2 threads, and trackpy's decode + tp.batch + tp.link
# (tools/bench_vs_trackpy.py) on 1 process and on 2 (tp.batch's processes=2; its linking is serial).
#
#   tools/bench_vs_trackpy.sh [ROUNDS=3] [DIR=/tmp/gf-job]     (BENCH_KEEP=DIR keeps the raw times there)
#
# trackpy is the user's: found by $PYTHON (default /usr/bin/python3) through PYTHONPATH or pip; numba is used
# when it is installed (Debian: python3-numba). Prints the machine load per round, then medians over the
# rounds: CPU s (user + sys, pool workers included), wall s, frames/s of wall time, the CPU ratio
# trackpy / grainflow (how many times less CPU grainflow needs), trackpy's steady CPU (decode + batch + link,
# without its import and numba compilation), and how far the two agree (features matched within 1.5 px).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds="${1:-3}" dir="${2:-/tmp/gf-job}" py="${PYTHON:-/usr/bin/python3}" gf="$here/build/bin/grainflow"
if [ ! -x "$gf" ]; then echo "$gf: not built; run bash scripts/build.sh" >&2; exit 2; fi
if ! tp_version=$("$py" -c "import trackpy; print(trackpy.__version__)" 2>/dev/null); then
  echo "trackpy cannot be imported by $py: install it (pip install trackpy numba; Debian 12 packages" \
       "neither pims nor trackpy, but python3-numba) or put a trackpy source tree on PYTHONPATH" >&2
  exit 2
fi
numba_ok=$("$py" -c "import trackpy.try_numba as t; print(t.NUMBA_AVAILABLE)")
[ "$numba_ok" = True ] || echo "warning: numba is not importable: trackpy runs its pure-Python engine" >&2
[ -d "$dir/png8" ] || "$here/build/bin/bench_track_job" --make "$dir"
if [ -n "${BENCH_KEEP:-}" ]; then out="$BENCH_KEEP"; mkdir -p "$out"  # keep the raw times and outputs there
else out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT; fi
: > "$out/times"
echo "trackpy $tp_version, numba $("$py" -c 'import numba; print(numba.__version__)' 2>/dev/null || echo none)," \
     "grainflow $("$gf" --version)" >&2
for r in $(seq "$rounds"); do
  echo "round $r/$rounds $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
  for input in png8 tif16 mjpeg.avi; do
    for threads in 1 2; do
      /usr/bin/time -f "%e %U %S" -o "$out/t" "$gf" track "$dir/$input" -c "$dir/job.yaml" \
        -o "$out/gf-$input-$threads.h5" --quiet --threads "$threads" > /dev/null
      echo "grainflow $input $threads $(cat "$out/t") -" >> "$out/times"
      /usr/bin/time -f "%e %U %S" -o "$out/t" "$py" "$here/tools/bench_vs_trackpy.py" "$dir/$input" \
        "$threads" "$out/tp-$input-$threads.npz" > "$out/tp.json"
      echo "trackpy $input $threads $(cat "$out/t") $(tr -d ' ' < "$out/tp.json")" >> "$out/times"
    done
  done
done
PYTHONPATH="$here/build/python${PYTHONPATH:+:$PYTHONPATH}" "$py" "$here/tools/bench_vs_trackpy.py" --summary "$out"
