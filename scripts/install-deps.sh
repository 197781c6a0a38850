#!/usr/bin/env bash
# Installs every Debian 12 package DiG-Fleet needs; skips what is already present.
# Run as root (CI and the developer machines run as root). Safe to run repeatedly.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config clang-format
  clang libclang-rt-14-dev  # libFuzzer for the fuzz targets
  libopencv-dev            # video I/O, drawing, DIS optical flow, HOG, DNN
  libeigen3-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev libboost-program-options-dev
  libbox2d-dev
  cyclonedds-dev cyclonedds-tools libcycloneddsidl0 openssl
  libtorch-dev
  # libtorch calls BLAS through libblas.so.3, which is Debian's reference BLAS unless OpenBLAS is
  # installed: the OpenMP build (it follows libtorch's thread count) makes DiG-Net's matrix
  # products 6 to 20 times faster (docs/results.md, "Faster on the CPU").
  libopenblas0-openmp
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)

missing=()
for package in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages and not root; run: sudo $0" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
