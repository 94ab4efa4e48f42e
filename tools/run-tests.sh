#!/usr/bin/env bash
# Quick start, step 2: build and run the whole test suite (GoogleTest suites and CLI end-to-end
# runs) with CTest. Installs missing packages first (a no-op when all are present).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
