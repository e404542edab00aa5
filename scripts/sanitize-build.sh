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
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CC=clang CXX=clang++ cmake -S "$here" -B "$here/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
  -DGRAINFLOW_FUZZ=ON -DGRAINFLOW_BUILD_TESTS=ON "-DGRAINFLOW_TEST_ARGS=--durations;yes;~[slow_under_asan]" -DGRAINFLOW_BUILD_BENCHMARKS=OFF -DGRAINFLOW_PYTHON=OFF -DGRAINFLOW_ARCH= \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san -fsanitize=fuzzer-no-link" >/dev/null
cmake --build "$here/build-asan" -j "${GRAINFLOW_JOBS:-2}" "$@"
