#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian 12 packages grainflow needs to build, test and run its report tests.
# Does nothing when they are all present. Run as root, or as a user with sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libopencv-dev libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev libtiff-dev libspng-dev
  libisal-dev libdeflate-dev zlib1g-dev
  libhdf5-dev libyaml-cpp-dev catch2 libcli11-dev libbenchmark-dev nlohmann-json3-dev
  gnuplot-nox chromium fonts-dejavu-core
  clang libclang-rt-14-dev clang-format-14
  python3-mdanalysis python3-ase python3-h5py python3-meshio
  liggghts
  python3-dev pybind11-dev python3-numpy python3-pandas python3-pytest python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
