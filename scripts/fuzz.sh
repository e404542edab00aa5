#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets of fuzz/ with clang under AddressSanitizer + UndefinedBehaviorSanitizer into
# build-fuzz/, then runs each on a copy of its seed corpus (fuzz/corpus/<target>).
#   bash scripts/fuzz.sh          # CI: 20 s per target
#   bash scripts/fuzz.sh 1800     # a long run: 1800 s per target (docs/BENCHMARKS.md has the figures)
# A crash leaves crash-* in the working directory: add it as a regression test (tests/core/test_safety.cpp).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-20}"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CC=clang CXX=clang++ cmake -S "$here" -B "$here/build-fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DGRAINFLOW_FUZZ=ON -DGRAINFLOW_BUILD_TESTS=OFF -DGRAINFLOW_BUILD_BENCHMARKS=OFF -DGRAINFLOW_ARCH= \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" > /dev/null
targets=(config tracks_csv tracks_h5)
cmake --build "$here/build-fuzz" -j "${GRAINFLOW_JOBS:-2}" --target "${targets[@]/#/fuzz_}"
for t in "${targets[@]}"; do
  work="$(mktemp -d)"
  cp "$here/fuzz/corpus/$t/"* "$work/"
  echo "fuzz_$t: $seconds s" >&2
  (cd "$work" && ASAN_OPTIONS=detect_leaks=0 "$here/build-fuzz/bin/fuzz_$t" -max_total_time="$seconds" \
     -max_len=65536 -print_final_stats=1 -timeout=10 "$work" 2>&1 | grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY" || true)
  if ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* > /dev/null 2>&1; then
    echo "fuzz_$t found a failing input: $(ls "$work"/crash-* "$work"/timeout-* 2>/dev/null | head -1)" >&2
    exit 1
  fi
  rm -rf "$work"
done
