#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing, then configures and builds grainflow into build/ (Release, ccache, -j2).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
# Paths relative to the clone, so that ccache hits across clones (CI builds a fresh clone).
export CCACHE_BASEDIR="$here"
cmake -S "$here" -B "$here/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$here/build" -j "${GRAINFLOW_JOBS:-2}"
