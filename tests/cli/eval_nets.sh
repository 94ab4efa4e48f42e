#!/usr/bin/env bash
# nerp eval-nets end to end: the shipped core model and a tiny one trained with the non-paper
# model keys (scene-centred inputs, relative moves) are measured on a tiny generated dataset;
# the report, nets.json and nets.png are written, the same seed gives the same bytes, and bad
# input is refused with a message naming what is wrong.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen.yaml" --out "$tmp/data" --problems 4 --seed 7 \
  --jobs 1 --quiet scene.num_objects=4 datagen.render_scale=0.25 datagen.points_per_object=64 \
  datagen.problems_per_shard=4 >/dev/null 2>&1 || fail "datagen failed"

out=$("$nerp" eval-nets --model "$root/models/default/core" --data "$tmp/data" --out "$tmp/a" \
  --quiet 2>&1) || fail "eval-nets failed: $out"
for key in "delta-proposal, goal moves, dropout off: median" "best of 16 dropout proposals" \
           "storage moves:" "goal net: ROC AUC" "selector: top-1 in the expert's valid moves"; do
  grep -q "$key" <<<"$out" || fail "report lacks '$key': $out"
done
[[ -s "$tmp/a/nets.json" ]] || fail "no nets.json"
head -c 8 "$tmp/a/nets.png" | grep -q PNG || fail "nets.png is not a PNG"
python3 - "$tmp/a/nets.json" <<'PY' || fail "nets.json figures out of range: $(cat "$tmp/a/nets.json")"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["goal_samples"] > 0 and j["samples"] >= j["goal_samples"]
for k in ("median", "mean", "p90", "best_of_b_median"):
    assert 0 <= j["delta_goal"][k] < 2, k
assert j["delta_goal"]["best_of_b_median"] <= j["delta_goal"]["p90"]
for v in (j["delta_goal"]["best_of_b_within_radius"], j["delta_storage"]["valid_fraction"],
          j["goal_net"]["auc_hard"], j["goal_net"]["auc_storage"],
          j["goal_net"]["auc_hard_by_observed_offset"], j["selector"]["top1_valid"],
          j["delta_storage"]["dropout_off_valid_fraction"], j["delta_storage"]["any_of_b_valid_fraction"],
          j["delta_storage"]["uniform_spot_valid_fraction"], j["delta_storage"]["expert_label_valid_fraction"]):
    assert 0 <= v <= 1
# The references: the expert chose its spots clear of the others, a uniform spot on the table is not;
# in the world (the true spots it chose from, with its gap) every one of its spots is clear.
ds = j["delta_storage"]
assert ds["expert_label_valid_fraction"] > ds["uniform_spot_valid_fraction"], ds
assert 0 <= ds["world_valid_fraction"] <= 1 and ds["world_expert_label_valid_fraction"] == 1, ds
# Every sample has B proposals: the share with a valid one is at least the share of valid ones.
assert j["delta_storage"]["any_of_b_valid_fraction"] >= j["delta_storage"]["valid_fraction"], j["delta_storage"]
# The expert's own picks are moves the expert could make: the valid set is not empty nonsense.
assert j["selector"]["label_valid"] >= 0.9, j["selector"]
PY
# Deterministic: the same seed, the same figures.
"$nerp" eval-nets --model "$root/models/default/core" --data "$tmp/data" --out "$tmp/b" --quiet \
  >/dev/null 2>&1 || fail "second eval-nets failed"
cmp -s "$tmp/a/nets.json" "$tmp/b/nets.json" || fail "same seed, different nets.json"

# A tiny model with the non-paper keys (nerp-sizes.yaml: scene-centred inputs, relative moves,
# free-region storage targets, occupancy columns, footprint radii) trains and is measured (its
# figures are whatever they are), and the planner runs on it (the radii reach it from
# perception).
"$nerp" train --config "$root/configs/train/nerp-sizes.yaml" --data "$tmp/data" \
  --out "$tmp/core" --quiet model.hidden=16 "model.selector_hidden=[16,8]" \
  "model.delta_hidden=[16,16,8,8]" "model.goal_hidden=[16,8]" data.node_position=top train.batch=4 train.threads=1 \
  train.epochs=1 data.val_fraction=0.25 \
  >"$tmp/log" 2>&1 || fail "core training with the non-paper keys failed: $(cat "$tmp/log")"
out=$("$nerp" eval-nets --model "$tmp/core" --data "$tmp/data" --quiet 2>&1) ||
  fail "eval-nets on the tiny model failed: $out"
grep -q "top node positions" <<<"$out" || fail "samples not made as the model was trained: $out"
grep -q "size_features: true" "$tmp/core/config.yaml" || fail "the run's config lacks size_features"
"$nerp" plan --data "$tmp/data" --problem 0 --model "$tmp/core" \
  --collision "$root/models/default/collision" --out "$tmp/plan" --quiet \
  episode.horizon=k+1 planner.n_rollouts=2 >"$tmp/log" 2>&1 ||
  fail "planning with the sized model failed: $(cat "$tmp/log")"
[[ -s "$tmp/plan/plan.json" ]] || fail "no plan.json from the sized model"

# Bad input.
msg=$("$nerp" eval-nets --model "$tmp/nothing" --data "$tmp/data" 2>&1)
[[ $? -eq 2 ]] || fail "missing model: expected exit 2: $msg"
grep -q "$tmp/nothing" <<<"$msg" || fail "missing model error does not name the folder: $msg"
msg=$("$nerp" eval-nets --model "$root/models/default/core" --data "$tmp/none" 2>&1)
[[ $? -eq 2 ]] || fail "missing data: expected exit 2: $msg"
grep -q "$tmp/none" <<<"$msg" || fail "missing data error does not name the folder: $msg"
msg=$("$nerp" eval-nets --model "$root/models/default/core" --data "$tmp/data" --proposals 0 2>&1)
[[ $? -eq 2 ]] || fail "--proposals 0: expected exit 2: $msg"
grep -q "proposals 0" <<<"$msg" || fail "--proposals 0 error unclear: $msg"
msg=$("$nerp" train --config "$root/configs/train/nerp.yaml" --data "$tmp/data" --out "$tmp/x" \
  --quiet model.coordinate_scale=-1 2>&1) && fail "negative coordinate_scale accepted"
grep -q "model.coordinate_scale" <<<"$msg" || fail "coordinate_scale error does not name the key: $msg"
echo "eval-nets: ok"
