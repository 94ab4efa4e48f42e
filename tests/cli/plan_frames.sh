#!/usr/bin/env bash
# nerp plan from camera frames (docs/design.md §15) end to end, with the shipped models: frames
# rendered by `nerp render --frames` go in, action.json + action.png come out, a --state file
# carries the session from one call to the next (the horizon, the pending action, the failed
# moves), the same seed gives the same action, and misuse is refused with a clear message and
# exit code 2.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/data" -q --problems 1 \
  scene.num_objects=3 >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
"$nerp" render --data "$tmp/data" --problem 0 --out "$tmp/fr" --frames >"$tmp/log" 2>&1 ||
  fail "render --frames: $(cat "$tmp/log")"
models=(--model "$root/models/default/core" --collision "$root/models/default/collision"
  --config "$root/configs/plan/nerp.yaml")
plan() {  # plan OUT [args...]
  local out="$1"; shift
  "$nerp" plan "${models[@]}" --current "$tmp/fr/initial" --target "$tmp/fr/target" \
    --out "$out" "$@"
}

plan "$tmp/a" --state "$tmp/state.json" >"$tmp/a.txt" 2>&1 || fail "plan: $(cat "$tmp/a.txt")"
grep -q "^decision 0: move node" "$tmp/a.txt" || fail "no move printed: $(cat "$tmp/a.txt")"
[[ -s "$tmp/a/action.png" ]] || fail "no action.png: $(ls "$tmp/a")"
python3 - "$tmp/a/action.json" "$tmp/state.json" <<'PY' || fail "action.json / state.json"
import json, math, sys
a = json.load(open(sys.argv[1]))
s = json.load(open(sys.argv[2]))
assert a["status"] == "move", a["status"]
assert a["move"] in ("goal", "storage")
for key in ("table", "camera", "base"):  # render --frames writes T_base_camera
    assert len(a["delta"][key]) == 3, key
    assert len(a["object"]["position"][key]) == 3, key
n = math.sqrt(sum(x * x for x in a["delta"]["table"]))
nb = math.sqrt(sum(x * x for x in a["delta"]["base"]))
assert abs(n - nb) < 1e-6 and n > 0.01, (n, nb)
assert len(a["object"]["points_camera"]) == a["object"]["points"] > 10
assert a["placements"] and a["placements"][0]["rank"] == 0
assert abs(a["table"]["size_x"] - 0) > 0.2 and a["table"]["size_y"] > 0.2
assert a["horizon"] == 6 and a["horizon_left"] == 6, (a["horizon"], a["horizon_left"])
assert a["nerp_version"] and len(a["models"]["core"]) == 64
assert s["format"] == "nerp-session-state/1" and s["decisions"] == 1 and s["pending"]
assert "table" in s
PY

# Without reporting on the pending action, the next call is refused; with a report it goes on.
msg=$(plan "$tmp/b" --state "$tmp/state.json" 2>&1)
[[ $? -eq 2 ]] || fail "an unreported action was accepted: $msg"
[[ "$msg" == *"has no report"* ]] || fail "unclear message: $msg"
plan "$tmp/b" --state "$tmp/state.json" --last-execution failed >"$tmp/b.txt" 2>&1 ||
  fail "plan after a failure: $(cat "$tmp/b.txt")"
python3 - "$tmp/state.json" "$tmp/a/action.json" "$tmp/b/action.json" <<'PY' || fail "failed move"
import json, sys
s = json.load(open(sys.argv[1]))
a, b = (json.load(open(p)) for p in sys.argv[2:])
assert s["decisions"] == 2 and len(s["failed_moves"]) == 1 and s["failed_in_row"] == 1, s
assert b["horizon_left"] == 6  # a failure gives the horizon back
if b["status"] == "move" and b["object"]["node"] == a["object"]["node"]:
    d = sum((x - y) ** 2 for x, y in zip(a["destination"]["table"], b["destination"]["table"]))
    assert d ** 0.5 > 0.03, "the failed move was proposed again"
PY

# The state belongs to its target frame: another target is refused, not planned with the old table.
msg=$("$nerp" plan "${models[@]}" --current "$tmp/fr/initial" --target "$tmp/fr/initial" \
  --out "$tmp/t" --state "$tmp/state.json" --last-execution ok 2>&1)
[[ $? -eq 2 && "$msg" == *"another target frame"* ]] || fail "a state reused for another target: $msg"

# The same frames and seed: the same action, byte for byte apart from the timings.
plan "$tmp/c" >/dev/null 2>&1 || fail "plan without --state failed"
python3 - "$tmp/a/action.json" "$tmp/c/action.json" <<'PY' || fail "not deterministic"
import json, sys
a, c = (json.load(open(p)) for p in sys.argv[1:])
for j in (a, c):
    j.pop("timing_s")
assert a == c, "different actions for the same frames and seed"
PY

# Misuse: a clear message naming what is wrong, exit code 2.
expect_error() {  # expect_error WHAT PATTERN COMMAND...
  local what="$1" pattern="$2"; shift 2
  local out
  out=$("$@" 2>&1)
  [[ $? -eq 2 ]] || fail "$what: expected exit code 2: $out"
  [[ "$out" == *"$pattern"* ]] || fail "$what: message lacks '$pattern': $out"
}
expect_error "existing action" "holds an action.json already" plan "$tmp/a"
expect_error "report without an action" "no action is pending" \
  plan "$tmp/d" --last-execution ok
expect_error "target without current" "--target needs --current" \
  "$nerp" plan "${models[@]}" --target "$tmp/fr/target" --out "$tmp/e"
expect_error "frames and data" "--data and --scene" \
  plan "$tmp/e" --data "$tmp/data"
expect_error "oracle perception" "no instance ids" \
  plan "$tmp/e" episode.perception.segmentation.method=oracle
rm "$tmp/fr/initial/depth.png"
expect_error "missing depth" "depth.png" plan "$tmp/e"
echo '{"format": "nerp-session-state/1"}' >"$tmp/bad-state.json"
expect_error "bad state" "bad-state.json" plan "$tmp/e" --state "$tmp/bad-state.json"
echo "ok"
