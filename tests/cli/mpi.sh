#!/usr/bin/env bash
# nerp datagen and eval across MPI ranks (issue 20, docs/design.md §16), on localhost. datagen:
# 2 and 3 ranks write the same bytes as one process; a job stopped part way resumes with another
# number of ranks (or none) to the same bytes; ranks started with different configs are refused
# at the start (no hang). eval: 2 ranks record the episodes of a one-process run, 3 ranks resume
# it, a setup error ends the job, a stopped job and one with a killed rank resume. train: 2
# ranks reach one process's weights within round-off, deterministically, and a 2-rank run
# resumes on 1 and 3 ranks.
# Commands that do not share their work refuse to run under mpirun.
source "$(dirname "$0")/../support/cli.bash" "$@"
command -v mpirun >/dev/null || fail "mpirun not found (tools/install-deps.sh installs openmpi-bin)"
"$nerp" --version >/dev/null || fail "nerp does not run"
# As root (CI) Open MPI needs --allow-run-as-root; 3 ranks on 2 cores need --oversubscribe.
mpi=(mpirun --allow-run-as-root --oversubscribe)
args=(--config "$root/configs/datagen.yaml" --problems 24 --seed 5 --jobs 1 --quiet
      scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32
      datagen.problems_per_shard=2)
sums() { (cd "$1" && sha256sum shard-*.h5 manifest.json); }

"$nerp" datagen "${args[@]}" --out "$tmp/one" >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
for n in 2 3; do
  timeout 300 "${mpi[@]}" -np $n "$nerp" datagen "${args[@]}" --out "$tmp/n$n" >"$tmp/log" 2>&1 ||
    fail "mpirun -np $n datagen: $(cat "$tmp/log")"
  [[ "$(sums "$tmp/n$n")" == "$(sums "$tmp/one")" ]] || fail "$n ranks wrote other bytes"
  ls "$tmp/n$n" | grep -q progress && fail "$n ranks left progress files: $(ls "$tmp/n$n")"
  [[ $(grep -c "^datagen: " "$tmp/log") -eq 1 ]] || fail "not one summary (rank 0's): $(cat "$tmp/log")"
done

# Stopped part way (SIGTERM to mpirun), resumed by another number of ranks: the same bytes.
stopped() {  # stopped SECONDS OUT command...
  local t="$1" out="$2"; shift 2
  "$@" --out "$out" >/dev/null 2>&1 &
  local pid=$!
  sleep "$t"
  kill -TERM "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}
slow=(--config "$root/configs/datagen.yaml" --problems 1000 --seed 6 --jobs 1 --quiet
      scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32
      datagen.problems_per_shard=2)
"$nerp" datagen "${slow[@]}" --out "$tmp/ref" >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
stopped 1.0 "$tmp/a" "${mpi[@]}" -np 2 "$nerp" datagen "${slow[@]}"
[[ -f "$tmp/a/manifest.json" ]] && fail "the 2-rank job was not stopped part way (too fast here)"
timeout 300 "$nerp" datagen "${slow[@]}" --out "$tmp/a" >"$tmp/log" 2>&1 ||
  fail "one process resuming a 2-rank job: $(cat "$tmp/log")"
[[ "$(sums "$tmp/a")" == "$(sums "$tmp/ref")" ]] || fail "a 2-rank job resumed alone: other bytes"
stopped 1.0 "$tmp/b" "$nerp" datagen "${slow[@]}"
[[ -f "$tmp/b/manifest.json" ]] && fail "the one-process job was not stopped part way"
timeout 300 "${mpi[@]}" -np 2 "$nerp" datagen "${slow[@]}" --out "$tmp/b" >"$tmp/log" 2>&1 ||
  fail "2 ranks resuming a one-process job: $(cat "$tmp/log")"
[[ "$(sums "$tmp/b")" == "$(sums "$tmp/ref")" ]] || fail "a one-process job resumed on 2 ranks: other bytes"
ls "$tmp/b" | grep -q '\.tmp\|progress' && fail "left temporary or progress files: $(ls "$tmp/b")"

# Ranks that disagree are refused at the start, each saying so, and the job ends.
out=$(timeout 120 "${mpi[@]}" -np 1 "$nerp" datagen "${args[@]}" --out "$tmp/c" : \
  -np 1 "$nerp" datagen "${args[@]}" --out "$tmp/c" scene.num_objects=2 2>&1)
rc=$?
[[ $rc -ne 0 && $rc -ne 124 ]] || fail "ranks with different configs: exit $rc: $out"
[[ "$out" == *"differs between rank 0 and rank 1"* ]] || fail "unclear mismatch error: $out"
# Only datagen, eval and train share their work; another command would run once per rank.
out=$(timeout 120 "${mpi[@]}" -np 2 "$nerp" export --help 2>&1)
[[ $? -ne 0 && "$out" == *"only datagen, eval and train share their work"* ]] || fail "export under mpirun: $out"

# nerp eval on 2 ranks: the episodes of a one-process --jobs 2 run, record for record (their
# wall-clock times aside), in one episodes.jsonl written by rank 0; one summary. (Every worker
# runs on one thread here, as with --jobs 2; one worker with planner.threads: 0 would differ in
# the last digits of its final errors, README "Running on a cluster".)
"$nerp" datagen --config "$root/configs/datagen-eval.yaml" --out "$tmp/eval/objects-5" -q \
  --problems 3 scene.num_objects=2 datagen.points_per_object=64 >"$tmp/log" 2>&1 ||
  fail "datagen for eval: $(cat "$tmp/log")"
eargs=(--config "$root/configs/eval/table1.yaml" -q runs="$tmp" problems=3 seeds=[1,2]
       only=[expert,heuristic,nerp] methods.heuristic.collision=geometric
       methods.nerp.model="$root/models/default/core" methods.nerp.collision="$root/models/default/collision")
records() {  # the records of a run folder without their timings, sorted
  python3 - "$1/episodes.jsonl" <<'PY'
import json, sys
rows = []
for line in open(sys.argv[1]):
    r = json.loads(line)
    for k in ("seconds", "decision_seconds"):
        r.pop(k, None)
    rows.append(json.dumps(r, sort_keys=True))
print("\n".join(sorted(rows)))
PY
}
"$nerp" eval "${eargs[@]}" --out "$tmp/e1" --jobs 2 >"$tmp/log" 2>&1 || fail "eval: $(cat "$tmp/log")"
timeout 600 "${mpi[@]}" -np 2 "$nerp" eval "${eargs[@]}" --out "$tmp/e2" --jobs 1 >"$tmp/log" 2>&1 ||
  fail "mpirun -np 2 eval: $(cat "$tmp/log")"
[[ $(wc -l <"$tmp/e2/episodes.jsonl") -eq 18 ]] || fail "2 ranks: expected 18 episodes: $(cat "$tmp/e2/episodes.jsonl")"
[[ "$(records "$tmp/e2")" == "$(records "$tmp/e1")" ]] || fail "2 ranks recorded other episodes"
[[ $(grep -c "^eval: " "$tmp/log") -eq 1 ]] || fail "not one summary (rank 0's): $(cat "$tmp/log")"
grep -q "on 2 workers (2 MPI ranks x 1)" "$tmp/e2/results.md" || fail "results.md does not say 2 ranks: $(cat "$tmp/e2/results.md")"
grep -q '"ranks": 2' "$tmp/e2/results.json" || fail "results.json does not record the ranks"
# Resumed by 3 ranks after more seeds were asked for: only the new episodes run, the same ones.
timeout 600 "${mpi[@]}" -np 3 "$nerp" eval "${eargs[@]}" --out "$tmp/e2" --jobs 1 --resume seeds=[1,2,3] \
  >"$tmp/log" 2>&1 || fail "mpirun -np 3 eval --resume: $(cat "$tmp/log")"
grep -q "(9 run now, 18 reused" "$tmp/log" || fail "3 ranks resuming: $(cat "$tmp/log")"
"$nerp" eval "${eargs[@]}" --out "$tmp/e1" --jobs 2 --resume seeds=[1,2,3] >"$tmp/log" 2>&1 ||
  fail "eval --resume: $(cat "$tmp/log")"
[[ "$(records "$tmp/e2")" == "$(records "$tmp/e1")" ]] || fail "3 ranks resuming recorded other episodes"
# A setup error (here: rerun without --resume) ends every rank with rank 0's message, no hang.
out=$(timeout 120 "${mpi[@]}" -np 2 "$nerp" eval "${eargs[@]}" --out "$tmp/e2" --jobs 1 2>&1)
rc=$?
[[ $rc -ne 0 && $rc -ne 124 ]] || fail "mpirun eval into a used folder: exit $rc: $out"
[[ "$out" == *"pass --resume to continue it"* ]] || fail "unclear error under mpirun: $out"
# Stopped part way (SIGTERM to mpirun): every recorded episode whole; one process resumes it to
# the same records.
eight=seeds=[1,2,3,4,5,6,7,8]
stopped 2.0 "$tmp/e3" "${mpi[@]}" -np 2 "$nerp" eval "${eargs[@]}" --jobs 1 $eight
n=$(cat "$tmp/e3/episodes.jsonl" 2>/dev/null | wc -l)
[[ $n -lt 72 ]] || fail "the 2-rank eval was not stopped part way (too fast here)"
timeout 600 "$nerp" eval "${eargs[@]}" --out "$tmp/e3" --jobs 2 --resume $eight >"$tmp/log" 2>&1 ||
  fail "resuming a stopped 2-rank eval: $(cat "$tmp/log")"
"$nerp" eval "${eargs[@]}" --out "$tmp/e1" --jobs 2 --resume $eight >"$tmp/log" 2>&1 ||
  fail "eval --resume: $(cat "$tmp/log")"
[[ "$(records "$tmp/e3")" == "$(records "$tmp/e1")" ]] || fail "a stopped 2-rank eval resumed to other episodes"
# A rank killed (SIGKILL, as a node failure would) ends the job: mpirun exits non-zero, no
# hang; every recorded episode is whole, and one process resumes the folder to the same records.
"${mpi[@]}" -np 2 "$nerp" eval "${eargs[@]}" --jobs 1 $eight --out "$tmp/e4" >"$tmp/log4" 2>&1 &
job=$!
victim=""
for _ in $(seq 100); do
  sleep 0.1
  for pid in $(pgrep -f -- "--out $tmp/e4"); do
    tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1" && victim=$pid
  done
  [[ -n "$victim" && -s "$tmp/e4/episodes.jsonl" ]] && break
done
[[ -n "$victim" ]] || fail "no rank 1 found to kill: $(cat "$tmp/log4")"
kill -KILL "$victim"
timeout 120 tail --pid=$job -f /dev/null || fail "the job hung after rank 1 was killed"
wait $job && fail "the job with a killed rank exited 0"
timeout 600 "$nerp" eval "${eargs[@]}" --out "$tmp/e4" --jobs 2 --resume $eight >"$tmp/log" 2>&1 ||
  fail "resuming after a killed rank: $(cat "$tmp/log")"
[[ "$(records "$tmp/e4")" == "$(records "$tmp/e1")" ]] || fail "a job with a killed rank resumed to other episodes"

# nerp train on 2 ranks (synchronous data parallelism; docs/design.md §16), with eq. 6's storage
# weights, goal negatives and dropout (configs/train/nerp-occupancy.yaml): the weights of one
# process within float round-off, the same bytes on a second 2-rank run, one metrics.csv; a run
# stopped after its first epoch on 2 ranks resumes on 1 and on 3.
"$nerp" datagen --config "$root/configs/datagen.yaml" --out "$tmp/tdata" --problems 8 --seed 3 \
  --jobs 1 --quiet scene.num_objects=3 datagen.render_scale=0.25 datagen.points_per_object=32 \
  datagen.problems_per_shard=4 >"$tmp/log" 2>&1 || fail "datagen for train: $(cat "$tmp/log")"
targs=(--config "$root/configs/train/nerp-occupancy.yaml" --data "$tmp/tdata" --quiet
       model.hidden=16 "model.selector_hidden=[16,8]" "model.delta_hidden=[16,16,8,8]"
       "model.goal_hidden=[16,8]" train.batch=8 train.threads=1 train.log_every=2
       train.val_every=3 train.checkpoint_every=2 data.val_fraction=0.2)
close_weights() {  # close_weights A B: max relative difference of two runs' weights <= 1e-3
  python3 - "$1/model.safetensors" "$2/model.safetensors" <<'PY'
import json, struct, sys
def read(path):
    raw = open(path, "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    out = {}
    for name, t in header.items():
        if name == "__metadata__":
            continue
        lo, hi = t["data_offsets"]
        out[name] = struct.unpack("<%df" % ((hi - lo) // 4), raw[8 + n + lo:8 + n + hi])
    return out
a, b = read(sys.argv[1]), read(sys.argv[2])
assert a.keys() == b.keys(), "other tensors"
worst = max(abs(x - y) / max(max(abs(v) for v in b[k]), 1e-12) for k in a for x, y in zip(a[k], b[k]))
print("max relative difference %.3g" % worst)
sys.exit(0 if worst <= 1e-3 else 1)
PY
}
"$nerp" train "${targs[@]}" --out "$tmp/t1" train.epochs=2 >"$tmp/log" 2>&1 || fail "train: $(cat "$tmp/log")"
for k in a b; do
  timeout 600 "${mpi[@]}" -np 2 "$nerp" train "${targs[@]}" --out "$tmp/t2$k" train.epochs=2 \
    >"$tmp/log" 2>&1 || fail "mpirun -np 2 train: $(cat "$tmp/log")"
done
[[ $(grep -c "^finished after" "$tmp/log") -eq 1 ]] || fail "not one summary (rank 0's): $(cat "$tmp/log")"
cmp -s "$tmp/t2a/model.safetensors" "$tmp/t2b/model.safetensors" || fail "two 2-rank runs: other bytes"
close_weights "$tmp/t2a" "$tmp/t1" >"$tmp/diff" || fail "2 ranks vs one process: $(cat "$tmp/diff")"
[[ $(wc -l <"$tmp/t2a/metrics.csv") -eq $(wc -l <"$tmp/t1/metrics.csv") ]] ||
  fail "2 ranks wrote another metrics.csv: $(cat "$tmp/t2a/metrics.csv")"
timeout 600 "${mpi[@]}" -np 2 "$nerp" train "${targs[@]}" --out "$tmp/t3" train.epochs=1 \
  >"$tmp/log" 2>&1 || fail "mpirun -np 2 train, first epoch: $(cat "$tmp/log")"
cp -r "$tmp/t3" "$tmp/t4"
"$nerp" train --resume "$tmp/t3" --quiet train.epochs=2 >"$tmp/log" 2>&1 ||
  fail "one process resuming a 2-rank run: $(cat "$tmp/log")"
close_weights "$tmp/t3" "$tmp/t1" >"$tmp/diff" || fail "resumed on 1: $(cat "$tmp/diff")"
timeout 600 "${mpi[@]}" -np 3 "$nerp" train --resume "$tmp/t4" --quiet train.epochs=2 >"$tmp/log" 2>&1 ||
  fail "3 ranks resuming a 2-rank run: $(cat "$tmp/log")"
close_weights "$tmp/t4" "$tmp/t1" >"$tmp/diff" || fail "resumed on 3: $(cat "$tmp/diff")"
# A batch that cannot be shared, and the collision trainer, are refused on every rank (no hang).
out=$(timeout 120 "${mpi[@]}" -np 3 "$nerp" train "${targs[@]}" --out "$tmp/t5" train.batch=2 2>&1)
rc=$?
[[ $rc -ne 0 && $rc -ne 124 && "$out" == *"cannot be shared among 3 MPI ranks"* ]] ||
  fail "a batch of 2 on 3 ranks: exit $rc: $out"
out=$(timeout 120 "${mpi[@]}" -np 2 "$nerp" train --config "$root/configs/train/collision.yaml" \
  --data "$tmp/tdata" --out "$tmp/t6" 2>&1)
rc=$?
[[ $rc -ne 0 && $rc -ne 124 && "$out" == *"collision trains on one process"* ]] ||
  fail "the collision trainer under mpirun: exit $rc: $out"
echo "ok"
