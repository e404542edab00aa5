#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole `grainflow track` job (start-up, decode, locate, link, velocities, writing tracks.h5) on the
# 20-frame 2000x830 sequences of `bench_track_job --make` (8-bit PNG, 16-bit TIFF, MJPEG), on 1 and 2 threads,
# for this build and a baseline build, alternately in one run; then the same on 1 frame (start-up).
#
#   tools/bench_track_job.sh BASELINE_GRAINFLOW [ROUNDS=3] [DIR=/tmp/gf-job]
#
# A baseline build of main: git clone --shared . /tmp/gf-base && git -C /tmp/gf-base checkout <commit> &&
# bash /tmp/gf-base/scripts/build.sh, then pass /tmp/gf-base/build/bin/grainflow.
# Prints medians over the rounds: wall s, frames/s (frames / wall), CPU s (user + sys); and whether both builds
# wrote the same tracks (the tracks.h5 files byte for byte).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="${1:?usage: $0 BASELINE_GRAINFLOW [ROUNDS] [DIR]}"
rounds="${2:-3}"
dir="${3:-/tmp/gf-job}"
new="$here/build/bin/grainflow"
[ -x "$base" ] || { echo "$base: not an executable" >&2; exit 2; }
[ -d "$dir/png8" ] || "$here/build/bin/bench_track_job" --make "$dir"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
: > "$out/times"
run() {  # which binary input threads last
  local which=$1 bin=$2 input=$3 threads=$4 last=$5
  /usr/bin/time -f "%e %U %S" -o "$out/t" "$bin" track "$dir/$input" -c "$dir/job.yaml" -o "$out/$which.h5" \
    --quiet --threads "$threads" --last "$last" > /dev/null
  echo "$which $input $threads $last $(cat "$out/t")" >> "$out/times"
}
same_values() {
  /usr/bin/python3 - "$1" "$2" <<'PY' 2>/dev/null || echo DIFFERENT
import sys, h5py, numpy as np
a, b = (h5py.File(p, "r")["tracks"] for p in sys.argv[1:3])
same = sorted(a) == sorted(b) and all(np.array_equal(a[k][()], b[k][()], equal_nan=True) for k in a)
same = same and dict(a.attrs).keys() == dict(b.attrs).keys()
print("same values (files differ in their bytes)" if same else "DIFFERENT")
PY
}
for r in $(seq "$rounds"); do
  echo "round $r/$rounds $(date -u +%H:%M:%S) load $(cut -d' ' -f1 /proc/loadavg)" >&2
  for input in png8 tif16 mjpeg.avi; do
    for threads in 1 2; do
      run base "$base" "$input" "$threads" -1
      run new "$new" "$input" "$threads" -1
      if [ "$r" = 1 ] && [ "$threads" = 1 ]; then
        # tracks.h5 stores no timestamps, so the same tracks and the same compression make the same file; a build
        # that compresses differently is compared value by value (h5py; h5diff is not installed here).
        same=$(cmp -s "$out/base.h5" "$out/new.h5" && echo "same (byte for byte)" || same_values "$out/base.h5" "$out/new.h5")
        echo "tracks of $input: baseline and this build $same" >&2
      fi
    done
    run base "$base" "$input" 1 0
    run new "$new" "$input" 1 0
  done
done
python3 - "$out/times" <<'PY'
import sys, statistics as st
rows = {}
for line in open(sys.argv[1]):
    which, inp, thr, last, wall, user, sysc = line.split()
    rows.setdefault((inp, thr, last, which), []).append((float(wall), float(user) + float(sysc)))
print("| input | threads | frames | baseline wall s | this wall s | baseline frames/s | this frames/s | speed-up (wall) | baseline CPU s | this CPU s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for inp in ("png8", "tif16", "mjpeg.avi"):
    for thr, last in (("1", "-1"), ("2", "-1"), ("1", "0")):
        b, n = rows[(inp, thr, last, "base")], rows[(inp, thr, last, "new")]
        frames = 20 if last == "-1" else 1
        bw, nw = st.median(w for w, _ in b), st.median(w for w, _ in n)
        bc, nc = st.median(c for _, c in b), st.median(c for _, c in n)
        print(f"| {inp} | {thr} | {frames} | {bw:.2f} | {nw:.2f} | {frames / bw:.1f} | {frames / nw:.1f} | {bw / nw:.2f}x | {bc:.2f} | {nc:.2f} |")
PY
