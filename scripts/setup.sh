#!/usr/bin/env bash
# Installs every system package flock needs on Debian 12. Idempotent; run as root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libhdf5-dev hdf5-tools zlib1g-dev
  liblcm-dev liblcm-bin
  libcmocka-dev libtomlplusplus-dev libcli11-dev libbenchmark-dev libpng-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi libunicorn-dev
  clang libclang-rt-14-dev libomp-14-dev afl++ valgrind
  iproute2 util-linux xz-utils
  python3-numpy python3-matplotlib python3-h5py
)

if [ "$(id -u)" -ne 0 ]; then
  echo "setup.sh: must run as root (it calls apt-get)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
apt-get update -q
for p in "${missing[@]}"; do
  if ! apt-cache show "$p" >/dev/null 2>&1; then
    echo "setup.sh: package '$p' is not available from the configured apt sources" >&2
    exit 1
  fi
done
apt-get install -y -q --no-install-recommends "${missing[@]}"

for p in "${missing[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    echo "setup.sh: package '$p' failed to install" >&2
    exit 1
  }
done
echo "setup.sh: installed ${#missing[@]} packages: ${missing[*]}"
