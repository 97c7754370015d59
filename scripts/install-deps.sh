#!/usr/bin/env bash
# Installs the Debian 12 packages the engine needs to build, test and run (idempotent: apt-get only
# installs what is missing). Run as root or with sudo available.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libvulkan-dev vulkan-tools mesa-vulkan-drivers vulkan-validationlayers glslang-tools
  libglfw3-dev libglm-dev nlohmann-json3-dev libstb-dev libzstd-dev
  libopenvdb-dev libopenvdb-tools libboost-dev
  libgtest-dev libbenchmark-dev
  xvfb xauth doxygen
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all packages present"
  exit 0
fi
sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
