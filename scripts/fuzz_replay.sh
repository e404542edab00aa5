#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Replays the final corpora of long fuzz runs (GRAINFLOW_FUZZ_KEEP=DIR bash scripts/fuzz.sh ...) under
# AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/): every input a UBSan-only long run kept, because it
# reached new code, is read once more by a process that sees memory errors too.
#   bash scripts/fuzz_replay.sh /tmp/final            # every target folder in /tmp/final
# Exits 1 at the first input that fails, and says which.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
kept="${1:?usage: fuzz_replay.sh DIR (the GRAINFLOW_FUZZ_KEEP folder of a long run)}"
[ -d "$kept" ] || { echo "fuzz_replay.sh: '$kept' is not a folder" >&2; exit 2; }
for dir in "$kept"/*/; do
  t="$(basename "$dir")"
  bin="$here/build-asan/bin/fuzz_$t"
  [ -x "$bin" ] || bash "$here/scripts/sanitize-build.sh" --target "fuzz_$t" >/dev/null
  log="$(mktemp)"
  # -runs=0: each input of the folder once, no mutation; the same limits as scripts/fuzz.sh.
  if ! (cd "$(dirname "$log")" && ASAN_OPTIONS=detect_leaks=0 "$bin" -runs=0 -timeout=15 -rss_limit_mb=2048 "$dir" > "$log" 2>&1); then
    tail -n 60 "$log" >&2
    echo "fuzz_replay.sh: fuzz_$t failed on an input of $dir (see above)" >&2
    exit 1
  fi
  echo "fuzz_$t: $(ls "$dir" | wc -l) inputs replayed under ASan + UBSan, $(grep -oE 'exec/s: [0-9]+' "$log" | tail -n 1)" >&2
  rm -f "$log"
done
