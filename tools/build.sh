#!/usr/bin/env bash
# Configures (once) and builds nerp in build/ (Release, -march=native). Extra args go to cmake.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/CMakeCache.txt ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
cmake --build build -j"$(nproc)"
