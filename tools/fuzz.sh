#!/usr/bin/env bash
# Fuzzes nerp's readers with libFuzzer (issue 16): builds the targets of tests/fuzz/ with clang,
# libFuzzer, ASan and UBSan in build-fuzz/ (core and sim, and the PCD reader), then runs each for SECONDS
# (default 60) on a working corpus seeded from tests/fuzz/corpus/<target>/, with a 2 GiB memory
# limit and a 10 s per-input limit. Prints one line per target: runs, new corpus entries and
# crashes (crash inputs land in build-fuzz/crashes/<target>/). Exit 1 when any target crashed,
# leaked, ran out of memory or timed out.
#   tools/fuzz.sh [SECONDS] [TARGET ...]      targets: safetensors config dataset pcd (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(safetensors config dataset pcd)
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS: expected a whole number, got '$seconds'" >&2; exit 2; }
for t in "${targets[@]}"; do
  [[ -f "tests/fuzz/fuzz_$t.cpp" ]] || { echo "fuzz.sh: no target '$t' (tests/fuzz/fuzz_$t.cpp)" >&2; exit 2; }
done
tools/install-deps.sh --fuzz
if [[ ! -f build-fuzz/CMakeCache.txt ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DNERP_FUZZ=ON \
    -DNERP_SANITIZE=ON -DNERP_OPENMP=OFF >/dev/null
fi
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/#/fuzz_}" >/dev/null
status=0
for t in "${targets[@]}"; do
  work="build-fuzz/corpus/$t" crashes="build-fuzz/crashes/$t"
  mkdir -p "$work" "$crashes"
  before=$(find "$work" -type f | wc -l)
  log="build-fuzz/fuzz_$t.log"
  rc=0
  ASAN_OPTIONS=detect_leaks=1 "build-fuzz/tests/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=65536 \
    -artifact_prefix="$crashes/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  after=$(find "$work" -type f | wc -l)
  found=$(find "$crashes" -type f | wc -l)
  echo "fuzz $t: ${seconds} s, $runs runs, corpus $before -> $after, crashes/leaks/timeouts: $found, exit $rc"
  if ((rc != 0 || found > 0)); then status=1; echo "  see $log and $crashes/"; fi
done
exit "$status"
