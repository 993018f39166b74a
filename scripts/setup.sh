#!/usr/bin/env bash
# Installs the Debian packages mkpose needs; a no-op when all are there.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libpcl-dev libopencv-dev libceres-dev libopenimageio-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfreenect-dev libyaml-cpp-dev libpng-dev libqhull-dev
  clang libclang-rt-14-dev
  python3 python3-matplotlib python3-numpy
  parallel
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
