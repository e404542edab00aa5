#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the test suite with clang under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/, through
# scripts/sanitize-build.sh) and runs it with ctest. Cases tagged [slow_under_asan] are left out; the release
# suite (scripts/test.sh) runs them. docs/sanitizers.md lists them and their times.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/sanitize-build.sh"
cd "$here/build-asan"
# halt_on_error: the first report fails the test. Leak checking is off: the suite checks memory errors and
# undefined behaviour; libhdf5 and OpenCV keep caches until exit that LeakSanitizer would report.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=0:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --output-on-failure -j "${GRAINFLOW_JOBS:-2}"
