#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing, builds, and runs the whole test suite (ctest).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
cd "$here/build"
ctest --output-on-failure -j "${GRAINFLOW_JOBS:-2}"
# The package a downstream project consumes: install, then build tests/consumer against the install tree.
bash "$here/scripts/test_consumer.sh"
