#!/usr/bin/env bash
# nerp datagen across MPI ranks (issue 20, docs/design.md §16), on localhost: 2 and 3 ranks
# write the same bytes as one process; a job stopped part way resumes with another number of
# ranks (or none) to the same bytes; ranks started with different configs are refused at the
# start (no hang); commands that do not share their work refuse to run under mpirun.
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
# Only datagen shares its work; another command would run once per rank.
out=$(timeout 120 "${mpi[@]}" -np 2 "$nerp" eval --help 2>&1)
[[ $? -ne 0 && "$out" == *"only datagen shares its work"* ]] || fail "eval under mpirun: $out"
echo "ok"
