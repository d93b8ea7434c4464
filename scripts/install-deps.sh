#!/usr/bin/env bash
# Installs the Debian 12 packages slvs needs, only those missing. Run as root.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libsundials-dev libnlopt-cxx-dev libsdp-dev libopencv-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libboost-dev libmpfi-dev
  libopenmpi-dev openmpi-bin
  python3 python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
