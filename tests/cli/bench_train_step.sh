#!/usr/bin/env bash
# nerp bench train-step end to end: it runs, reports what it measured, and rejects bad options.
source "$(dirname "$0")/../support/cli.bash" "$@"

out=$("$nerp" bench train-step --batch 4 --objects 3 --steps 2 --warmup 1 2>&1) || fail "small run failed: $out"
for word in "median" "graphs/s" "GFLOP/s achieved" "GEMM peak" "of peak" "peak memory"; do
  grep -q "$word" <<<"$out" || fail "report lacks '$word': $out"
done

"$nerp" bench train-step --help | grep -q -- "--objects" || fail "--help does not list --objects"

for bad in "--batch 0" "--objects 0" "--objects 65" "--steps 0" "--threads -1"; do
  # shellcheck disable=SC2086
  msg=$("$nerp" bench train-step $bad 2>&1) && fail "'$bad' was accepted"
  opt=${bad%% *}
  grep -q -- "$opt" <<<"$msg" || fail "error for '$bad' does not name $opt: $msg"
done

"$nerp" bench no-such-bench >/dev/null 2>&1 && fail "unknown benchmark accepted"
"$nerp" >/dev/null 2>&1 && fail "no subcommand accepted"
echo "bench_train_step: ok"
