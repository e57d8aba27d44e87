#!/usr/bin/env bash
# Installs, from Debian's archive, everything the build, the tests and the main job need on a
# fresh Debian 12 machine. Idempotent: apt skips what is already there.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev libode-dev libsundials-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libboost-dev
  clang libclang-rt-14-dev
  can-utils user-mode-linux kmod iproute2
  python3-numpy python3-scipy python3-cvxopt python3-matplotlib python3-can
  python3-distributed python3-dask python3-yaml
  pybind11-dev python3-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
