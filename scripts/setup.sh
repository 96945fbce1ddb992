#!/usr/bin/env bash
# Installs every system package flock needs on Debian 12. Idempotent; run as root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libhdf5-dev hdf5-tools zlib1g-dev liblzma-dev
  liblcm-dev liblcm-bin libsodium-dev
  libcmocka-dev libtomlplusplus-dev libcli11-dev libpng-dev libeigen3-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi libunicorn-dev
  clang libclang-rt-14-dev libomp-14-dev universal-ctags
  libopenmpi-dev openmpi-bin
  iproute2 util-linux xz-utils
  python3-numpy python3-matplotlib python3-h5py python3-venv python3-lxml
  chromium chromium-driver
)

if [ "$(id -u)" -ne 0 ]; then
  echo "setup.sh: must run as root (it calls apt-get)" >&2
  exit 1
fi

# The project's Python environment: .venv/ at the repository root, from Debian's python3 (with its
# numpy, h5py, matplotlib, lxml), plus the pinned packages of requirements.txt. pip runs only when
# requirements.txt changed since the last install (its hash is kept in .venv/flock-requirements.sha256).
# The project's own package, python/flock, is put on the venv's path by a .pth file (no copy: the
# venv always runs the tree's code).
python_env() {
  local root venv req stamp sum
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  venv=$root/.venv req=$root/requirements.txt stamp=$root/.venv/flock-requirements.sha256
  sum=$(sha256sum "$req" | cut -d' ' -f1)
  local imports="import jsbsim, pymavlink.DFReader, atheris, pyproj, lcm, websockets, numpy, h5py, matplotlib"
  if [ -x "$venv/bin/python" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$sum" ] &&
    "$venv/bin/python" -c "$imports" 2>/dev/null; then
    echo "setup.sh: python environment .venv up to date"
    flock_package "$venv" "$root"
    return 0
  fi
  rm -f "$stamp"
  # A venv made from another interpreter (pyvenv.cfg's home) does not see Debian's numpy and h5py:
  # make it anew from Debian's python3.
  if [ -x "$venv/bin/python" ] && ! "$venv/bin/python" -c "import numpy, h5py, matplotlib" 2>/dev/null; then
    echo "setup.sh: .venv does not see Debian's python3 packages; making it anew"
    /usr/bin/python3 -m venv --clear --system-site-packages "$venv"
  fi
  [ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/python" -m pip install -q --no-deps -r "$req" && "$venv/bin/python" -c "$imports" || {
    echo "setup.sh: installing requirements.txt into .venv failed" >&2
    exit 1
  }
  echo "$sum" >"$stamp"
  echo "setup.sh: python environment .venv installed from requirements.txt"
  flock_package "$venv" "$root"
}

# flock_package VENV ROOT: ROOT/python (the package flock) on VENV's module path.
flock_package() {
  local venv=$1 root=$2 site
  site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
  echo "$root/python" >"$site/flock.pth"
  "$venv/bin/python" -c "import flock, sys; sys.exit(flock.__file__ != '$root/python/flock/__init__.py')" || {
    echo "setup.sh: the package python/flock is not importable from .venv" >&2
    exit 1
  }
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all ${#packages[@]} packages already installed"
  python_env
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
python_env
