#!/usr/bin/env bash
# Installs the Debian 12 packages nerp needs to build and test. Idempotent: quiet and quick
# when everything is present. Pass --fixtures to also install what tools/make_fixtures.py needs
# (PyTorch; OpenBLAS's threaded build, or torch falls back to the slow reference BLAS), or
# --fuzz for what tools/fuzz.sh needs (clang and its libFuzzer runtime).
set -euo pipefail

BUILD_PKGS=(
  build-essential cmake git pkg-config
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev
  libbullet-dev
  libpcl-dev libopencv-dev
  liblzf-dev                  # cloud.pcd frames' binary_compressed data (graph/pcd_cloud.cpp)
  libhdf5-dev
  libsuitesparse-dev
  libopenblas-openmp-dev libopenblas-serial-dev   # core/gemm.cpp (OpenMP build; -DNERP_OPENMP=OFF)
  python3                     # the CLI tests read JSON outputs with it
  openmpi-bin libopenmpi-dev  # mpirun -np N nerp datagen (core/distributed.cpp)
  libcpp-httplib-dev          # nerp serve (tools/cli/serve.cpp): the HTTP/JSON planning service
  python3-dev python3-pybind11 python3-numpy python3-pytest   # the Python module (python/) and its tests
)
FIXTURE_PKGS=(python3 python3-numpy python3-torch libopenblas0-pthread)
FUZZ_PKGS=(clang libclang-rt-14-dev)   # tools/fuzz.sh: clang's libFuzzer, ASan and UBSan

want=("${BUILD_PKGS[@]}")
if [[ "${1:-}" == "--fixtures" ]]; then want+=("${FIXTURE_PKGS[@]}"); fi
if [[ "${1:-}" == "--fuzz" ]]; then want+=("${FUZZ_PKGS[@]}"); fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then exit 0; fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
