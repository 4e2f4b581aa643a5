#!/usr/bin/env bash
# Installs the Debian 12 packages DenseReward needs to build and run (with --test: and to test).
# Safe to rerun: when every package is already installed it touches nothing (and needs no network).
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache git
  libeigen3-dev libyaml-cpp-dev libcli11-dev
  libmujoco-dev libqhull-dev libbullet-dev libsimbody-dev
  liburdfdom-dev libconsole-bridge-dev libassimp-dev libopencv-dev libtinyxml2-dev
  libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  libhdf5-dev zlib1g-dev python3-h5py nlohmann-json3-dev libcpp-httplib-dev libssl-dev
  libfcl-dev libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libgtest-dev libgmock-dev libbenchmark-dev libblas3 liblapack3
  libtorch-dev libonnx-dev libprotobuf-dev
  pybind11-dev python3-dev python3-numpy
)
# With --test: what only the test suite needs (the HTML report is checked in headless Chromium;
# sharded runs are started with mpirun; the fuzz harnesses are built with clang and libFuzzer;
# the fault-injection test finds worker processes with pgrep; the downloaded-assets test fetches
# pybullet's wheel from PyPI with pip; the third-party readers run in a virtual environment; the
# VLM client's https test makes its certificate with openssl; LeRobot's video decoder loads FFmpeg's libraries).
if [ "${1:-}" = "--test" ]; then
  packages+=(chromium chromium-driver python3-selenium python3-pil python3-pip python3-venv openmpi-bin clang
             libclang-rt-14-dev procps openssl libavdevice59)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install_deps: missing packages (${missing[*]}); run this script as root" >&2
  exit 1
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${missing[@]}"
