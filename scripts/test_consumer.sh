#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs build/ into build/install and builds tests/consumer against that tree alone, then runs it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$here/build/install"
rm -rf "$prefix" "$here/build/consumer"
cmake --install "$here/build" --prefix "$prefix" > /dev/null
test -x "$prefix/bin/grainflow"
# No installed header names HDF5 (its helpers are internal to the build tree).
if grep -rlE '#include <(H5Cpp|hdf5)\.h>|H5::|hid_t' "$prefix/include/grainflow"; then
  echo "installed headers above name HDF5" >&2
  exit 1
fi
"$prefix/bin/grainflow" --version
cmake -S "$here/tests/consumer" -B "$here/build/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$here/build/consumer" -j "${GRAINFLOW_JOBS:-2}" > /dev/null
"$here/build/consumer/consumer"
# The Python package of the install tree alone (not build/python): import it and read an RGBA frame, which needs
# the OpenCV codecs module installed beside it.
py_site="$(ls -d "$prefix"/lib/python3*/dist-packages 2>/dev/null | head -n 1)"
if [ -n "$py_site" ]; then
  PYTHONPATH="$py_site" /usr/bin/python3 -c "import grainflow, sys; f = grainflow.read_frames(sys.argv[1], last=0); \
assert f.images.shape == (1, 424, 640), f.images.shape; print('installed python package:', grainflow.__file__)" \
    "$here/data_samples/real/bulk_water"
fi
