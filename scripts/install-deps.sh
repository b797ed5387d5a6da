#!/usr/bin/env bash
# Installs the Debian 12 packages avalanche builds and runs with, if any are missing.
# Needs root (or sudo) for apt-get; does nothing when everything is present.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libxsimd-dev xtl-dev libtbb-dev libhdf5-dev doctest-dev
  libcli11-dev libtomlplusplus-dev libfftw3-dev nlohmann-json3-dev libboost-dev
  python3-matplotlib python3-h5py python3-numpy
  python3-dev pybind11-dev python3-pybind11 python3-pytest
  python3-nbclient python3-ipykernel
  snakemake
  clang-format
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
