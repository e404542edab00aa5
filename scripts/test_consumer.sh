#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs build/ into build/install and builds tests/consumer against that tree alone, then runs it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$here/build/install"
rm -rf "$prefix" "$here/build/consumer"
cmake --install "$here/build" --prefix "$prefix" > /dev/null
test -x "$prefix/bin/grainflow"
"$prefix/bin/grainflow" --version
cmake -S "$here/tests/consumer" -B "$here/build/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$here/build/consumer" -j "${GRAINFLOW_JOBS:-2}" > /dev/null
"$here/build/consumer/consumer"
