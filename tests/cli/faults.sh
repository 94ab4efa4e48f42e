#!/usr/bin/env bash
# Faults a long job must survive (issue 16): a full disk during datagen, training and evaluation
# (a small tmpfs; skipped with a message where this machine cannot mount one) gives a clean
# error with exit 2 and nothing half-written, and the run completes with --resume (or a rerun)
# once there is space, to the bytes of an uninterrupted run; a kill -9 at several points of
# datagen, core training, collision training and evaluation resumes to the same bytes; a second
# writer into a busy folder is refused.
source "$(dirname "$0")/../support/cli.bash" "$@"

data_args=(--config "$root/configs/datagen.yaml" --problems 8 --seed 3 --jobs 1 --quiet
           scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32
           datagen.problems_per_shard=2)
train_args=(--config "$root/configs/train/nerp.yaml" --quiet model.hidden=16
            "model.selector_hidden=[16,8]" "model.delta_hidden=[16,16,8,8]"
            "model.goal_hidden=[16,8]" train.batch=4 train.threads=1 train.log_every=2
            train.val_every=3 train.checkpoint_every=2 data.val_fraction=0.2 train.epochs=3)
coll_args=(--config "$root/configs/train/collision.yaml" --quiet model.num_points=32
           model.max_neighbours=16 "model.sa1_hidden=[8,8,16]" "model.sa2_hidden=[16,16]"
           "model.global_hidden=[32,32]" "model.head_hidden=[16,8]" pairs.pairs_per_problem=12
           pairs.views_per_problem=2 train.batch=8 train.threads=1 train.log_every=2
           train.val_every=3 train.checkpoint_every=2 data.val_fraction=0.25 train.epochs=3)
eval_args=(--config "$root/configs/eval/table1.yaml" -q runs="$tmp" problems=4 seeds=[1]
           only=[expert,heuristic] methods.heuristic.collision=geometric --jobs 2)
sums() { (cd "$1" && sha256sum shard-*.h5 manifest.json); }
episodes() { sed 's/"decision_seconds":\[[^]]*\]//; s/"seconds":[0-9.e+-]*//g' "$1/episodes.jsonl" | sort; }

# References, uninterrupted.
"$nerp" datagen "${data_args[@]}" --out "$tmp/data" >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
"$nerp" train "${train_args[@]}" --data "$tmp/data" --out "$tmp/run" >"$tmp/log" 2>&1 ||
  fail "train: $(cat "$tmp/log")"
"$nerp" train "${coll_args[@]}" --data "$tmp/data" --out "$tmp/coll" >"$tmp/log" 2>&1 ||
  fail "collision train: $(cat "$tmp/log")"
"$nerp" datagen --config "$root/configs/datagen-eval.yaml" --out "$tmp/eval/objects-5" -q \
  --problems 4 scene.num_objects=2 datagen.points_per_object=64 >"$tmp/log" 2>&1 ||
  fail "datagen (eval set): $(cat "$tmp/log")"
"$nerp" eval "${eval_args[@]}" --out "$tmp/ev" >"$tmp/log" 2>&1 || fail "eval: $(cat "$tmp/log")"

# ---- kill -9 at several points, then resume ------------------------------------------------
killed_at() {  # killed_at SECONDS command...: start it, kill -9 after SECONDS (if still running)
  local t="$1"; shift
  "$@" >/dev/null 2>&1 &
  local pid=$!
  sleep "$t"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}
for t in 0.2 0.5 0.9; do
  rm -rf "$tmp/k"
  killed_at "$t" "$nerp" datagen "${data_args[@]}" --out "$tmp/k"
  "$nerp" datagen "${data_args[@]}" --out "$tmp/k" >"$tmp/log" 2>&1 || fail "datagen resume after kill at $t s: $(cat "$tmp/log")"
  [[ "$(sums "$tmp/k")" == "$(sums "$tmp/data")" ]] || fail "datagen killed at $t s resumed to other bytes"
  ls "$tmp/k" | grep -q '\.tmp' && fail "datagen left a temporary file: $(ls "$tmp/k")"

  rm -rf "$tmp/k"
  killed_at "$t" "$nerp" train "${train_args[@]}" --data "$tmp/data" --out "$tmp/k"
  if [[ -f "$tmp/k/config.yaml" ]]; then
    "$nerp" train --resume "$tmp/k" --quiet >"$tmp/log" 2>&1 || fail "train resume after kill at $t s: $(cat "$tmp/log")"
  else  # killed before the run folder existed: a fresh start
    rm -rf "$tmp/k"
    "$nerp" train "${train_args[@]}" --data "$tmp/data" --out "$tmp/k" >"$tmp/log" 2>&1 || fail "train: $(cat "$tmp/log")"
  fi
  cmp -s "$tmp/k/model.safetensors" "$tmp/run/model.safetensors" || fail "training killed at $t s resumed to other weights"

  rm -rf "$tmp/k"
  killed_at "$t" "$nerp" train "${coll_args[@]}" --data "$tmp/data" --out "$tmp/k"
  if [[ -f "$tmp/k/config.yaml" ]]; then
    "$nerp" train --resume "$tmp/k" --quiet >"$tmp/log" 2>&1 || fail "collision resume after kill at $t s: $(cat "$tmp/log")"
  else
    rm -rf "$tmp/k"
    "$nerp" train "${coll_args[@]}" --data "$tmp/data" --out "$tmp/k" >"$tmp/log" 2>&1 || fail "collision train: $(cat "$tmp/log")"
  fi
  cmp -s "$tmp/k/model.safetensors" "$tmp/coll/model.safetensors" || fail "collision training killed at $t s resumed to other weights"

  rm -rf "$tmp/k"
  killed_at "$t" "$nerp" eval "${eval_args[@]}" --out "$tmp/k"
  resume=(); [[ -f "$tmp/k/eval.json" ]] && resume=(--resume)
  "$nerp" eval "${eval_args[@]}" --out "$tmp/k" "${resume[@]}" >"$tmp/log" 2>&1 || fail "eval resume after kill at $t s: $(cat "$tmp/log")"
  [[ "$(episodes "$tmp/k")" == "$(episodes "$tmp/ev")" ]] || fail "eval killed at $t s resumed to other episodes"
done

# ---- two writers into one folder: the second is refused while the first runs --------------
busy_args=(--config "$root/configs/datagen.yaml" --problems 400 --seed 3 --jobs 1 --quiet
           scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32)
"$nerp" datagen "${busy_args[@]}" --out "$tmp/busy" >/dev/null 2>&1 &
busy=$!
for _ in $(seq 100); do [[ -f "$tmp/busy/.nerp.lock" ]] && break; sleep 0.1; done
msg=$("$nerp" datagen "${busy_args[@]}" --out "$tmp/busy" 2>&1) && fail "a second datagen into a busy folder was accepted"
grep -q "in use by another nerp process (pid $busy: nerp datagen)" <<<"$msg" || fail "busy-folder error unclear: $msg"
kill -9 "$busy"; wait "$busy" 2>/dev/null
# The kill released the lock: the next run into the folder gets past it (stopped after 3 s).
msg=$(timeout 3 "$nerp" datagen "${busy_args[@]}" --out "$tmp/busy" 2>&1)
grep -q "in use" <<<"$msg" && fail "the lock outlived its killed holder: $msg"

# ---- a full disk ----------------------------------------------------------------------------
disk="$tmp/disk"
mkdir -p "$disk"
if ! mount -t tmpfs -o size=64k tmpfs "$disk" 2>/dev/null; then
  echo "faults: full-disk cases skipped: this machine cannot mount a tmpfs (needs root)"
  echo "faults: ok (kills only)"
  exit 0
fi
trap 'umount "$disk" 2>/dev/null; rm -rf "$tmp"' EXIT
full() {  # full SIZE: an empty disk of that size
  umount "$disk" && mount -t tmpfs -o "size=$1" tmpfs "$disk" || fail "cannot remount the tmpfs"
}
space() { mount -o remount,size=64m "$disk" || fail "cannot grow the tmpfs"; }
expect_full() {  # expect_full WHAT command...: exit 2, the reason named, no temporary file left
  local what="$1"; shift
  local msg rc
  msg=$("$@" 2>&1); rc=$?
  [[ $rc -eq 2 ]] || fail "$what on a full disk: exit $rc, expected 2: $msg"
  grep -qi "no space left on device" <<<"$msg" || fail "$what on a full disk: reason not named: $msg"
  find "$disk" -name '*.tmp*' | grep -q . && fail "$what left temporary files: $(find "$disk" -name '*.tmp*')"
  return 0
}

full 64k
expect_full datagen "$nerp" datagen "${data_args[@]}" --out "$disk/data"
space
"$nerp" datagen "${data_args[@]}" --out "$disk/data" >"$tmp/log" 2>&1 || fail "datagen after space is back: $(cat "$tmp/log")"
[[ "$(sums "$disk/data")" == "$(sums "$tmp/data")" ]] || fail "datagen after a full disk gave other bytes"

full 160k
expect_full train "$nerp" train "${train_args[@]}" --data "$tmp/data" --out "$disk/run"
space
"$nerp" train --resume "$disk/run" --quiet >"$tmp/log" 2>&1 || fail "train resume after space is back: $(cat "$tmp/log")"
cmp -s "$disk/run/model.safetensors" "$tmp/run/model.safetensors" || fail "training after a full disk gave other weights"

for size in 12k 24k; do
  full "$size"
  expect_full "eval ($size)" "$nerp" eval "${eval_args[@]}" --out "$disk/ev"
  space
  resume=(); [[ -f "$disk/ev/eval.json" ]] && resume=(--resume)
  "$nerp" eval "${eval_args[@]}" --out "$disk/ev" "${resume[@]}" >"$tmp/log" 2>&1 || fail "eval after space is back: $(cat "$tmp/log")"
  [[ "$(episodes "$disk/ev")" == "$(episodes "$tmp/ev")" ]] || fail "eval after a full disk ($size) gave other episodes"
  rm -rf "$disk/ev"
done
echo "faults: ok"
