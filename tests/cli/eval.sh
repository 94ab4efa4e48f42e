#!/usr/bin/env bash
# nerp eval end to end on a tiny problem set (2 problems of 2 objects, 1 seed, the expert and the
# heuristic with the geometric collision test): results written, reruns refused without
# --resume, resume runs nothing new, a missing set names its datagen command, exit codes.
set -u
nerp="$1"
fail() { echo "FAIL: $*"; exit 1; }
here=$(cd "$(dirname "$0")" && pwd)
root="$here/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$nerp" eval --help >"$tmp/help" 2>&1 || fail "eval --help failed"
for w in --config --out --jobs --resume problems=50 results.md; do
  grep -q -- "$w" "$tmp/help" || fail "eval --help does not mention $w"
done

# The set, as configs/eval/table1.yaml names it under runs=$tmp.
"$nerp" datagen --config "$root/configs/datagen-eval.yaml" --out "$tmp/eval/objects-5" -q \
  --problems 2 scene.num_objects=2 datagen.points_per_object=64 >"$tmp/log" 2>&1 ||
  fail "datagen: $(cat "$tmp/log")"
args=(--config "$root/configs/eval/table1.yaml" -q runs="$tmp" problems=2 seeds=[1]
      only=[expert,heuristic] methods.heuristic.collision=geometric)

out=$("$nerp" eval "${args[@]}" --out "$tmp/run" --jobs 2 2>&1) || fail "eval failed: $out"
for f in episodes.jsonl results.json results.csv results.md results.png config.yaml eval.json; do
  [[ -s "$tmp/run/$f" ]] || fail "eval did not write $f"
done
[[ $(wc -l <"$tmp/run/episodes.jsonl") -eq 4 ]] || fail "expected 4 episodes: $(cat "$tmp/run/episodes.jsonl")"
grep -q "| Model-based expert | 2 |" "$tmp/run/results.md" || fail "no expert row: $(cat "$tmp/run/results.md")"
grep -q "| Classical (heuristic, parallelized) | 2 |" "$tmp/run/results.md" || fail "no heuristic row"
grep -q "90.67 ± 0.60" "$tmp/run/results.md" || fail "paper numbers missing"
grep -q '"datagen_seed": 1000' "$tmp/run/results.json" || fail "results.json lacks the datagen seed"
grep -q '"nerp_version": "nerp ' "$tmp/run/results.json" || fail "results.json lacks the version"
[[ $(wc -l <"$tmp/run/results.csv") -eq 3 ]] || fail "results.csv: expected a header and 2 rows"
grep -q "4 of 4 episodes recorded (4 run now" <<<"$out" || fail "summary line: $out"

# A second run into the folder needs --resume, and then has nothing to do.
msg=$("$nerp" eval "${args[@]}" --out "$tmp/run" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "rerun without --resume: exit $rc, expected 2: $msg"
grep -q -- "--resume" <<<"$msg" || fail "rerun error does not mention --resume: $msg"
out=$("$nerp" eval "${args[@]}" --out "$tmp/run" --resume 2>&1) || fail "resume failed: $out"
grep -q "(0 run now, 4 reused" <<<"$out" || fail "resume reran episodes: $out"
[[ $(wc -l <"$tmp/run/episodes.jsonl") -eq 4 ]] || fail "resume appended episodes"

# Bad input: exit 2 with the key or the command that fixes it, nothing written.
msg=$("$nerp" eval --config "$root/configs/eval/table1.yaml" --out "$tmp/never" runs="$tmp/none" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "missing set: exit $rc"
grep -q "nerp datagen --config configs/datagen-eval.yaml --out $tmp/none/eval/objects-5" <<<"$msg" ||
  fail "missing-set error lacks the datagen command: $msg"
msg=$("$nerp" eval "${args[@]}" --out "$tmp/never" methods.expert.settings.goal_tolerence=1 2>&1) && fail "typo accepted"
grep -q "did you mean 'methods.expert.settings.goal_tolerance'" <<<"$msg" || fail "typo error unclear: $msg"
[[ ! -e "$tmp/never" ]] || fail "bad input wrote output"
echo "OK"
