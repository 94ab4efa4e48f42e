#!/usr/bin/env bash
# nerp train end to end on a tiny generated dataset: a run extended with --resume equals a run
# that was never stopped (byte-identical weights, same loss curve), and bad input is refused.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen.yaml" --out "$tmp/data" --problems 6 --seed 3 \
  --jobs 1 --quiet scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32 \
  datagen.problems_per_shard=3 >/dev/null 2>&1 || fail "datagen failed"

small=(model.hidden=16 "model.selector_hidden=[16,8]" "model.delta_hidden=[16,16,8,8]"
       "model.goal_hidden=[16,8]" train.batch=4 train.threads=1 train.log_every=2
       train.val_every=3 train.checkpoint_every=2 data.val_fraction=0.2)
cfg="$root/configs/train/nerp.yaml"

"$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/straight" --quiet "${small[@]}" \
  train.epochs=3 >"$tmp/log1" 2>&1 || fail "training failed: $(cat "$tmp/log1")"
for f in config.yaml metrics.csv curves.png model.safetensors best.safetensors run.json; do
  [[ -s "$tmp/straight/$f" ]] || fail "run folder lacks $f"
done

"$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/resumed" --quiet "${small[@]}" \
  train.epochs=1 >/dev/null 2>&1 || fail "first part failed"
"$nerp" train --resume "$tmp/resumed" --quiet train.epochs=3 >"$tmp/log2" 2>&1 ||
  fail "resume failed: $(cat "$tmp/log2")"
cmp -s "$tmp/straight/model.safetensors" "$tmp/resumed/model.safetensors" ||
  fail "resumed weights differ from the uninterrupted run"
# best.safetensors holds no wall-clock time: the same bytes however the run was split.
cmp -s "$tmp/straight/best.safetensors" "$tmp/resumed/best.safetensors" ||
  fail "best.safetensors differs between the uninterrupted and the resumed run"
diff <(cut -d, -f1-11 "$tmp/straight/metrics.csv") <(cut -d, -f1-11 "$tmp/resumed/metrics.csv") \
  >/dev/null || fail "resumed loss curve differs"

expect_error() {  # expect_error WORD command...: non-zero exit and WORD in the message
  local word="$1"; shift
  local msg
  msg=$("$@" 2>&1) && fail "accepted: $*"
  grep -q -- "$word" <<<"$msg" || fail "error for '$*' lacks '$word': $msg"
}
expect_error "train.bacth" "$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/x" train.bacth=3
expect_error "train.batch" "$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/x" train.batch=0
expect_error "already holds a run" "$nerp" train --config "$cfg" --data "$tmp/data" --out "$tmp/straight"
expect_error "config.yaml" "$nerp" train --resume "$tmp/nothing-here"
expect_error "encoder." "$nerp" train --resume "$tmp/resumed" model.hidden=24 train.epochs=4
expect_error "manifest" "$nerp" train --config "$cfg" --data "$tmp/no-data" --out "$tmp/y"
[[ ! -e "$tmp/x/checkpoints" ]] || fail "a refused run left files behind"
# A resumed run continues on its own dataset; another --data is refused, naming both.
cp -r "$tmp/data" "$tmp/data2"
expect_error "trains on $tmp/data" "$nerp" train --resume "$tmp/resumed" --data "$tmp/data2"
# A damaged metrics.csv is named with its line, not "internal error: stoll".
cp -r "$tmp/resumed" "$tmp/damaged"
printf 'garbage,row\n' >>"$tmp/damaged/metrics.csv"
expect_error "metrics.csv: line" "$nerp" train --resume "$tmp/damaged" train.epochs=4
# A run stopped before its first checkpoint (only config.yaml, a partial metrics.csv) resumes
# from step 0 to the uninterrupted run's weights.
mkdir -p "$tmp/early"
cp "$tmp/straight/config.yaml" "$tmp/early/"
head -1 "$tmp/straight/metrics.csv" >"$tmp/early/metrics.csv"
"$nerp" train --resume "$tmp/early" --quiet >"$tmp/log3" 2>&1 || fail "resume without a checkpoint: $(cat "$tmp/log3")"
cmp -s "$tmp/straight/model.safetensors" "$tmp/early/model.safetensors" ||
  fail "a run resumed from no checkpoint differs from the uninterrupted one"
# nerp export: half-precision weights, same tensor names, about half the size.
"$nerp" export --run "$tmp/straight" --out "$tmp/exported" >/dev/null 2>&1 || fail "export failed"
for f in config.yaml run.json model.safetensors; do
  [[ -s "$tmp/exported/$f" ]] || fail "export lacks $f"
done
full=$(stat -c %s "$tmp/straight/model.safetensors")
half=$(stat -c %s "$tmp/exported/model.safetensors")
(( half * 10 < full * 6 && half * 10 > full * 4 )) || fail "f16 export is $half bytes vs $full"
grep -q '"F16"' <(head -c 4000 "$tmp/exported/model.safetensors") || fail "export is not F16"
grep -q '"F32"' <(head -c 4000 "$tmp/exported/model.safetensors") && fail "export kept F32 tensors"
expect_error "not a finished training run" "$nerp" export --run "$tmp/nothing-here" --out "$tmp/z"
# Export never replaces a model or a run's weights silently.
expect_error "not empty" "$nerp" export --run "$tmp/straight" --out "$tmp/exported"
"$nerp" export --run "$tmp/straight" --out "$tmp/exported" --force >/dev/null 2>&1 || fail "export --force failed"
before=$(sha256sum <"$tmp/straight/model.safetensors")
expect_error "the run folder itself" "$nerp" export --run "$tmp/straight" --out "$tmp/straight" --force
[[ "$(sha256sum <"$tmp/straight/model.safetensors")" == "$before" ]] || fail "export changed the run's weights"
echo "train_resume: ok"
