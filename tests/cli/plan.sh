#!/usr/bin/env bash
# nerp plan end to end on a tiny generated dataset with tiny, barely trained networks: the run
# writes its log and pictures, the same seed gives the same decisions, a scene file works, and
# bad input is refused with a clear message. `nerp bench plan` runs too.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen.yaml" --out "$tmp/data" --problems 4 --seed 5 \
  --jobs 1 --quiet scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32 \
  datagen.problems_per_shard=4 >/dev/null 2>&1 || fail "datagen failed"
"$nerp" train --config "$root/configs/train/nerp.yaml" --data "$tmp/data" --out "$tmp/core" \
  --quiet model.hidden=16 "model.selector_hidden=[16,8]" "model.delta_hidden=[16,16,8,8]" \
  "model.goal_hidden=[16,8]" train.batch=4 train.threads=1 train.epochs=1 \
  data.val_fraction=0.25 >"$tmp/log" 2>&1 || fail "core training failed: $(cat "$tmp/log")"
"$nerp" train --config "$root/configs/train/collision.yaml" --data "$tmp/data" --out "$tmp/coll" \
  --quiet "model.sa1_hidden=[8,8]" "model.sa2_hidden=[8]" "model.global_hidden=[16]" \
  "model.head_hidden=[8]" model.num_points=32 train.epochs=1 train.threads=1 \
  pairs.pairs_per_problem=4 pairs.views_per_problem=1 data.val_fraction=0.25 >"$tmp/log" 2>&1 ||
  fail "collision training failed: $(cat "$tmp/log")"

cfg="$root/configs/plan/nerp.yaml"
small=(planner.n_rollouts=2 planner.num_proposals=4)
# With the collision net (untrained: it may reject everything; the run must still be orderly).
"$nerp" plan --model "$tmp/core" --collision "$tmp/coll" --data "$tmp/data" --problem 1 \
  --out "$tmp/net" --config "$cfg" -q "${small[@]}" >"$tmp/net.txt" 2>&1 ||
  fail "plan with the collision net failed: $(cat "$tmp/net.txt")"
grep -q "^result: " "$tmp/net.txt" || fail "no result line: $(cat "$tmp/net.txt")"
# Without it the tiny model's moves are executed: steps, pictures, log.
run() {  # run OUT [overrides...]
  local out="$1"; shift
  "$nerp" plan --model "$tmp/core" --data "$tmp/data" --problem 2 --out "$out" --config "$cfg" \
    -q "${small[@]}" planner.collision=none "$@"
}
run "$tmp/a" >"$tmp/a.txt" 2>&1 || fail "plan failed: $(cat "$tmp/a.txt")"
for f in plan.json config.yaml episode.png step-01.png; do
  [[ -s "$tmp/a/$f" ]] || fail "output lacks $f: $(ls "$tmp/a")"
done
steps=$(grep -c "^step " "$tmp/a.txt")
[[ $steps -ge 1 ]] || fail "no decision printed: $(cat "$tmp/a.txt")"
[[ $(ls "$tmp/a"/step-*.png | wc -l) -eq $steps ]] || fail "one picture per printed step expected"
python3 - "$tmp/a/plan.json" "$steps" <<'EOF' || fail "plan.json is not as expected"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["nerp_version"].startswith("nerp "), j["nerp_version"]
assert j["seed"] == 0 and j["problem"] == 2 and j["planner"] == "nerp[collision=none]"
assert len(j["steps"]) == int(sys.argv[2]), (len(j["steps"]), sys.argv[2])
s = j["steps"][0]
for k in ("node", "delta", "proposals", "rejected", "timing_s", "true_error_m", "executed"):
    assert k in s, k
assert len(s["proposals"]) == 4 and len(s["rejected"]) == 4
r = j["result"]
assert r["horizon"] >= 2 and r["horizon"] % 2 == 0 and set(r["success"]) == {"0.005000", "0.010000", "0.020000"}, r
assert len(j["scene"]["objects"]) == 3
t = j["table"]  # configs/plan/nerp.yaml estimates the table from the target view
assert t["source"] == "estimated" and t["inliers"] > 500, t
m = t["world_from_table"]
assert abs(m[2][2]) > 0.999 and abs(m[2][3]) < 0.005 and m[3] == [0, 0, 0, 1], m  # on the table, z up
assert 0 <= t["extent_error_m"] < 0.02, t
EOF
# Same seed, same decisions (timings aside).
run "$tmp/b" >"$tmp/b.txt" 2>&1 || fail "second plan failed"
strip() { sed -E 's/plan [0-9.]+ s//; s/median planning time [0-9.]+ s.*//' "$1"; }
diff <(strip "$tmp/a.txt") <(strip "$tmp/b.txt") >/dev/null || fail "same seed, other decisions"

# A scene file: two objects that trade places.
cat >"$tmp/scene.yaml" <<'EOF'
table: {size_x: 0.8, size_y: 0.6}
camera: {distance: 0.9, elevation_deg: 60, azimuth_deg: -90}
objects:
  0: {family: box, params: [0.07, 0.06, 0.08], initial: [-0.1, 0.0, 0], target: [0.1, 0.0, 0]}
  1: {family: cylinder, params: [0.035, 0.1], initial: [0.1, 0.0, 0], target: [-0.1, 0.0, 0]}
EOF
"$nerp" plan --model "$tmp/core" --scene "$tmp/scene.yaml" --out "$tmp/scene" --config "$cfg" \
  -q "${small[@]}" planner.collision=none >"$tmp/s.txt" 2>&1 || fail "scene plan: $(cat "$tmp/s.txt")"
grep -q "2 objects" "$tmp/s.txt" || fail "scene file not used: $(cat "$tmp/s.txt")"
# The simulator's table instead: plan.json says so, with its sides.
"$nerp" plan --model "$tmp/core" --scene "$tmp/scene.yaml" --out "$tmp/scene-true" --config "$cfg" \
  -q "${small[@]}" planner.collision=none episode.perception.table=true >"$tmp/st.txt" 2>&1 ||
  fail "scene plan, the simulator's table: $(cat "$tmp/st.txt")"
python3 - "$tmp/scene-true/plan.json" <<'EOF' || fail "plan.json's true table is not as expected"
import json, sys
t = json.load(open(sys.argv[1]))["table"]
assert t["source"] == "true" and "world_from_table" not in t and t["size_m"] == [0.8, 0.6], t
EOF
# A folder that holds a plan is not written into again without --force, which replaces it.
msg=$(run "$tmp/a" 2>&1) && fail "a second plan into a plan's folder was accepted"
grep -q "pass --force" <<<"$msg" || fail "existing --out error unclear: $msg"
touch "$tmp/a/step-99.png" "$tmp/a/notes.txt"
run "$tmp/a" --force >/dev/null 2>&1 || fail "plan --force failed"
[[ ! -e "$tmp/a/step-99.png" ]] || fail "--force kept a previous plan's step picture"
[[ -e "$tmp/a/notes.txt" ]] || fail "--force removed a file that is not a plan's"
[[ -s "$tmp/a/plan.json" ]] || fail "--force wrote no plan.json"

expect_error() {  # expect_error WORD command...: exit code 2 and WORD in the message
  local word="$1"; shift
  local msg rc
  msg=$("$@" 2>&1); rc=$?
  [[ $rc -eq 2 ]] || fail "exit $rc (expected 2) for: $* -> $msg"
  grep -q -- "$word" <<<"$msg" || fail "error for '$*' lacks '$word': $msg"
}
p=("$nerp" plan --model "$tmp/core" --data "$tmp/data" --out "$tmp/x" --config "$cfg" -q)
expect_error "out of range" "${p[@]}" --problem 4 planner.collision=none
expect_error "collision RUN" "${p[@]}" --problem 0
expect_error "planner.n_rollout" "${p[@]}" --problem 0 planner.n_rollout=3
expect_error "no objects" "${p[@]/#$tmp\/x/$tmp/no-objects}" --problem 0 planner.collision=none \
  episode.perception.segmentation.method=oracle episode.perception.segmentation.oracle_min_points=100000
cp -r "$tmp/core" "$tmp/wrong" && sed -i 's/hidden: 16/hidden: 24/' "$tmp/wrong/config.yaml"
expect_error "encoder." "$nerp" plan --model "$tmp/wrong" --data "$tmp/data" --problem 0 \
  --out "$tmp/x" -q planner.collision=none
expect_error "not a core-model run folder" "$nerp" plan --model "$tmp/data" --data "$tmp/data" \
  --out "$tmp/x" -q planner.collision=none
{
  echo "table: {size_x: 4.0, size_y: 4.0}"
  echo "objects:"
  for k in $(seq 0 64); do
    x=$(awk -v k="$k" 'BEGIN { printf "%.2f", -1.6 + 0.4 * (k % 9) }')
    y=$(awk -v k="$k" 'BEGIN { printf "%.2f", -1.6 + 0.4 * int(k / 9) }')
    echo "  $k: {family: box, params: [0.04, 0.04, 0.04], initial: [$x, $y, 0], target: [$x, $y, 0]}"
  done
} >"$tmp/many.yaml"
expect_error "at most 64" "$nerp" plan --model "$tmp/core" --scene "$tmp/many.yaml" --out "$tmp/x" \
  -q planner.collision=none
sed 's/initial: \[0.1, 0.0, 0\]/initial: [-0.09, 0.0, 0]/' "$tmp/scene.yaml" >"$tmp/overlap.yaml"
expect_error "overlaps object" "$nerp" plan --model "$tmp/core" --scene "$tmp/overlap.yaml" \
  --out "$tmp/x" -q planner.collision=none

"$nerp" bench plan --model "$tmp/core" --objects 3 --decisions 2 -q "${small[@]}" \
  planner.collision=none >"$tmp/bench.txt" 2>&1 || fail "bench plan failed: $(cat "$tmp/bench.txt")"
grep -q "GEMM peak" "$tmp/bench.txt" || fail "bench prints no GEMM peak: $(cat "$tmp/bench.txt")"
grep -qE "^ +3 +[0-9]+ " "$tmp/bench.txt" || fail "bench has no 3-object row: $(cat "$tmp/bench.txt")"
echo "plan: ok"
