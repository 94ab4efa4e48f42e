#!/usr/bin/env bash
# The sanitizer pass (issue 16): builds the library suites and the fuzz targets' corpus replays
# with AddressSanitizer + UndefinedBehaviorSanitizer (NERP_SANITIZE, in build-asan/, -O1 so that
# the build fits CI's time) and runs them; any report fails the run. The suites: core, autograd,
# nn, graph, sim and the fuzz corpora (train/ and plan/ and the CLI scripts are left out: under
# ASan they would take longer than CI allows; their code is exercised through the tests that
# run here only where it is in those modules).
set -euo pipefail
cd "$(dirname "$0")/.."
suites=(test_core test_autograd test_nn test_graph test_sim fuzz_safetensors fuzz_config fuzz_dataset fuzz_pcd)
if [[ ! -f build-asan/CMakeCache.txt ]]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DNERP_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" >/dev/null
fi
cmake --build build-asan -j"$(nproc)" --target "${suites[@]}"
# halt_on_error: the first report fails the test; detect_leaks: LeakSanitizer too.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
cd build-asan
ctest --output-on-failure -j"$(nproc)" --timeout 900 -E '^cli\.|_NOT_BUILT$'
