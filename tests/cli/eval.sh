#!/usr/bin/env bash
# nerp eval end to end on a tiny problem set (2 problems of 2 objects, 1 seed, the expert and the
# heuristic with the geometric collision test): results written, reruns refused without
# --resume, resume runs nothing new, a missing set names its datagen command, exit codes.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" eval --help >"$tmp/help" 2>&1 || fail "eval --help failed"
for w in --config --out --jobs --resume --allow-version-change problems=50 results.md; do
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
grep -Eq "Throughput: this call ran 4 episodes in [0-9.]+ s on 2 workers \([0-9.]+ episodes/s\); mean episode wall time \(one worker, all recorded episodes\): objects-5 [0-9.]+ s" \
  "$tmp/run/results.md" || fail "no throughput line: $(cat "$tmp/run/results.md")"
grep -q '"datagen_seed": 1000' "$tmp/run/results.json" || fail "results.json lacks the datagen seed"
grep -q '"nerp_version": "nerp ' "$tmp/run/results.json" || fail "results.json lacks the version"
[[ $(wc -l <"$tmp/run/results.csv") -eq 3 ]] || fail "results.csv: expected a header and 2 rows"
grep -q "4 of 4 episodes recorded (4 run now" <<<"$out" || fail "summary line: $out"

# The protocol of issue 15: a Wilson interval per row, the lower bound on the moves, and every
# episode with its build and model hash.
grep -q "95% interval (%)" "$tmp/run/results.md" || fail "no Wilson interval: $(cat "$tmp/run/results.md")"
grep -q "| Model-based expert | 2 | 100.00 ± 0.00 | 34.24 – 100.00 |" "$tmp/run/results.md" ||
  fail "expert row lacks its interval: $(cat "$tmp/run/results.md")"
grep -q "Steps against the optimum" "$tmp/run/results.md" || fail "no move bound table"
grep -q '"min_moves":3' "$tmp/run/episodes.jsonl" || fail "2-object swaps need 3 moves: $(head -1 "$tmp/run/episodes.jsonl")"
grep -q '"nerp_version":"nerp ' "$tmp/run/episodes.jsonl" || fail "episodes lack the version"
grep -q '"model_hash":"[0-9a-f]\{64\}"' "$tmp/run/episodes.jsonl" || fail "episodes lack the model hash"

# A second run into the folder needs --resume, and then has nothing to do.
msg=$("$nerp" eval "${args[@]}" --out "$tmp/run" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "rerun without --resume: exit $rc, expected 2: $msg"
grep -q -- "--resume" <<<"$msg" || fail "rerun error does not mention --resume: $msg"
out=$("$nerp" eval "${args[@]}" --out "$tmp/run" --resume 2>&1) || fail "resume failed: $out"
grep -q "(0 run now, 4 reused" <<<"$out" || fail "resume reran episodes: $out"
[[ $(wc -l <"$tmp/run/episodes.jsonl") -eq 4 ]] || fail "resume appended episodes"

# Another build's folder: --resume refuses and says how to go on; --allow-version-change goes on
# and records it in eval.json.
cp -r "$tmp/run" "$tmp/old"
sed -i 's/"nerp_version": "nerp [^"]*"/"nerp_version": "nerp 0.0.0 (0000000)"/' "$tmp/old/eval.json"
msg=$("$nerp" eval "${args[@]}" --out "$tmp/old" --resume 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "resume across builds: exit $rc, expected 2: $msg"
grep -q "nerp version: recorded 'nerp 0.0.0 (0000000)'" <<<"$msg" || fail "version error unclear: $msg"
grep -q -- "--allow-version-change" <<<"$msg" || fail "version error does not say how to go on: $msg"
out=$("$nerp" eval "${args[@]}" --out "$tmp/old" --resume --allow-version-change 2>&1) ||
  fail "resume with --allow-version-change failed: $out"
grep -q '"allowed_by": "--allow-version-change"' "$tmp/old/eval.json" || fail "change not recorded: $(cat "$tmp/old/eval.json")"

# A validation set (configs/datagen-val.yaml) drawn with the test set's seed is refused.
"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/val" -q --problems 2 \
  scene.num_objects=2 datagen.points_per_object=64 seed=1000 >"$tmp/log" 2>&1 ||
  fail "datagen val: $(cat "$tmp/log")"
grep -q 'split: validation' "$tmp/val/manifest.json" || fail "the manifest does not record the split"
cat >"$tmp/both.yaml" <<EOF2
base: $root/configs/eval/table1.yaml
problem_sets:
  val:
    data: "$tmp/val"
EOF2
msg=$("$nerp" eval --config "$tmp/both.yaml" --out "$tmp/never" -q runs="$tmp" problems=2 seeds=[1] \
      only=[expert] 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "shared seed: exit $rc, expected 2: $msg"
grep -q "problem_sets.val.data and problem_sets.objects-5.data: .*share datagen seed 1000" <<<"$msg" ||
  fail "shared-seed error unclear: $msg"

# Bad input: exit 2 with the key or the command that fixes it, nothing written.
msg=$("$nerp" eval --config "$root/configs/eval/table1.yaml" --out "$tmp/never" runs="$tmp/none" 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "missing set: exit $rc"
grep -q "nerp datagen --config configs/datagen-eval.yaml --out $tmp/none/eval/objects-5" <<<"$msg" ||
  fail "missing-set error lacks the datagen command: $msg"
msg=$("$nerp" eval "${args[@]}" --out "$tmp/never" methods.expert.settings.goal_tolerence=1 2>&1) && fail "typo accepted"
grep -q "did you mean 'methods.expert.settings.goal_tolerance'" <<<"$msg" || fail "typo error unclear: $msg"
[[ ! -e "$tmp/never" ]] || fail "bad input wrote output"
echo "OK"
