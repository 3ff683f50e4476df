#!/usr/bin/env bash
# Installs what scenelab needs to build and test on Debian 12, from Debian's packages only.
# Idempotent: packages already installed are left as they are, and apt is not touched at all
# when nothing is missing. Run as root (no sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev libopencv-dev libpcl-dev libglpk-dev libboost-graph-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  # VTK 9.1's CMake config (pulled in by PCL's) needs an MPI development package: see
  # cmake/ScenelabDependencies.cmake.
  mpi-default-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup-debian.sh: missing packages (${missing[*]}); run this script as root" >&2
    exit 1
  fi
  echo "setup-debian.sh: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
