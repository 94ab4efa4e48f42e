#!/usr/bin/env bash
# nerp train with task: collision end to end on a tiny generated dataset: the run folder is
# complete, a run extended with --resume equals a run that was never stopped (byte-identical
# weights, same loss curve), and bad input is refused naming the file or key.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen.yaml" --out "$tmp/data" --problems 4 --seed 5 \
  --jobs 1 --quiet scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32 \
  datagen.problems_per_shard=2 >/dev/null 2>&1 || fail "datagen failed"

cfg="$root/configs/train/collision.yaml"
small=(model.num_points=32 model.max_neighbours=16 "model.sa1_hidden=[8,8,16]"
       "model.sa2_hidden=[16,16]" "model.global_hidden=[32,32]" "model.head_hidden=[16,8]"
       pairs.pairs_per_problem=12 pairs.views_per_problem=2 train.batch=8 train.threads=1
       train.log_every=2 train.val_every=3 train.checkpoint_every=2 data.val_fraction=0.25)

"$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/straight" --quiet "${small[@]}" \
  train.epochs=3 >"$tmp/log1" 2>&1 || fail "training failed: $(cat "$tmp/log1")"
for f in config.yaml metrics.csv curves.png model.safetensors best.safetensors run.json \
         pairs.safetensors; do
  [[ -s "$tmp/straight/$f" ]] || fail "run folder lacks $f"
done
grep -q "task: collision" "$tmp/straight/config.yaml" || fail "config.yaml lacks the task"
grep -q '"acc_far_2cm"' "$tmp/straight/run.json" || fail "run.json lacks the far-accuracy metric"
grep -q "accuracy |d| < 5 mm" "$tmp/log1" || fail "summary lacks the binned accuracy: $(cat "$tmp/log1")"

"$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/resumed" --quiet "${small[@]}" \
  train.epochs=1 >/dev/null 2>&1 || fail "first part failed"
# --resume reads the pairs back from RUN/pairs.safetensors (and the clouds from data.path).
"$nerp" train --resume "$tmp/resumed" --quiet train.epochs=3 >"$tmp/log2" 2>&1 ||
  fail "resume failed: $(cat "$tmp/log2")"
cmp -s "$tmp/straight/pairs.safetensors" "$tmp/resumed/pairs.safetensors" ||
  fail "the same seed made other pairs"
cmp -s "$tmp/straight/model.safetensors" "$tmp/resumed/model.safetensors" ||
  fail "resumed weights differ from the uninterrupted run"
# best.safetensors holds no wall-clock time: the same bytes however the run was split.
cmp -s "$tmp/straight/best.safetensors" "$tmp/resumed/best.safetensors" ||
  fail "best.safetensors differs between the uninterrupted and the resumed run"
diff <(cut -d, -f1-12 "$tmp/straight/metrics.csv") <(cut -d, -f1-12 "$tmp/resumed/metrics.csv") \
  >/dev/null || fail "resumed loss curve differs"

expect_error() {  # expect_error WORD command...: exit code 2 and WORD in the message
  local word="$1"; shift
  local msg rc
  msg=$("$@" 2>&1); rc=$?
  [[ $rc -eq 2 ]] || fail "exit code $rc (expected 2) for: $* ($msg)"
  grep -q -- "$word" <<<"$msg" || fail "error for '$*' lacks '$word': $msg"
}
expect_error "pairs.pairs_per_problme" "$nerp" train --config "$cfg" --data "$tmp/data" \
  --out "$tmp/x" pairs.pairs_per_problme=3
expect_error "model.num_points" "$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/x" \
  model.num_points=many
expect_error "task" "$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/x" task=colision
expect_error "already holds a run" "$nerp" train --config "$cfg" --data "$tmp/data" \
  --out "$tmp/straight"
expect_error "sa1." "$nerp" train --resume "$tmp/resumed" "model.sa1_hidden=[8,8,24]" \
  train.epochs=4
expect_error "pairs.pairs_per_problem" "$nerp" train --resume "$tmp/resumed" \
  pairs.pairs_per_problem=13 train.epochs=4
printf 'task: collision\ntrain:\n  batch: [8]\n' >"$tmp/bad.yaml"
expect_error "bad.yaml: train.batch" "$nerp" train --config "$tmp/bad.yaml" --data "$tmp/data" \
  --out "$tmp/x"
[[ ! -e "$tmp/x" ]] || fail "a refused run left files behind"
"$nerp" train --help | grep -q "collision" || fail "train --help does not mention the collision net"
echo "train_collision: ok"
