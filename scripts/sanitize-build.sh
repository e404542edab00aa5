#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Configures and builds build-asan/: clang with AddressSanitizer + UndefinedBehaviorSanitizer, the test suite
# and the libFuzzer targets in one tree (scripts/asan.sh and scripts/fuzz.sh both use it, so CI compiles once).
# The libraries carry libFuzzer's coverage instrumentation (fuzzer-no-link) so that the fuzzers are guided by
# the code they test; the test binaries only pay a few percent for it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
export CCACHE_BASEDIR="$here"
# No Python module (GRAINFLOW_PYTHON=OFF): an instrumented extension cannot be loaded into Debian's uninstrumented
# python3 without preloading the sanitizer runtime; the release suite tests it.
# GRAINFLOW_SANITIZERS=undefined builds build-ubsan/ instead: UBSan alone, for the long fuzz runs (an ASan
# process pays a fresh mmap and page faults for every large allocation, and libhdf5 makes one per file open:
# docs/BENCHMARKS.md, "Fuzzing"); their final corpora are replayed under ASan + UBSan.
sanitizers="${GRAINFLOW_SANITIZERS:-address,undefined}"
case "$sanitizers" in
  address,undefined) tree="$here/build-asan" ;;
  undefined) tree="$here/build-ubsan" ;;
  *) echo "sanitize-build.sh: GRAINFLOW_SANITIZERS must be 'address,undefined' or 'undefined'" >&2; exit 2 ;;
esac
san="-fsanitize=$sanitizers -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CC=clang CXX=clang++ cmake -S "$here" -B "$tree" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
  -DGRAINFLOW_FUZZ=ON -DGRAINFLOW_BUILD_TESTS=ON "-DGRAINFLOW_TEST_ARGS=--durations;yes;~[slow_under_asan]" -DGRAINFLOW_BUILD_BENCHMARKS=OFF -DGRAINFLOW_PYTHON=OFF -DGRAINFLOW_ARCH= \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san -fsanitize=fuzzer-no-link" >/dev/null
cmake --build "$tree" -j "${GRAINFLOW_JOBS:-2}" "$@"
