#!/usr/bin/env bash
# nerp plan --executor panda on a two-object scene with the shipped models: the Panda carries the
# moves out, plan.json names the executor and every step's failure mode, the arm's frames are
# written; the executor can also come from the config, a bad name is refused, and
# `nerp bench mppi` reports a control-step latency.
source "$(dirname "$0")/../support/cli.bash" "$@"

cat >"$tmp/scene.yaml" <<'EOF'
table: {size_x: 0.8, size_y: 0.6}
camera: {distance: 0.9, elevation_deg: 60, azimuth_deg: -90}
objects:
  0: {family: box, params: [0.05, 0.05, 0.08], initial: [-0.1, 0.1, 0], target: [0.1, -0.1, 0]}
  1: {family: cylinder, params: [0.03, 0.1], initial: [0.1, 0.1, 0], target: [-0.1, -0.1, 0]}
EOF
cfg="$root/configs/plan/nerp.yaml"
models=(--model "$root/models/default/core" --collision "$root/models/default/collision")
small=(planner.n_rollouts=4 planner.num_proposals=8)
"$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/a" --config "$cfg" -q \
  --executor panda "${small[@]}" >"$tmp/a.txt" 2>&1 || fail "plan --executor panda: $(cat "$tmp/a.txt")"
grep -q "executor panda" "$tmp/a.txt" || fail "not the panda executor: $(cat "$tmp/a.txt")"
grep -q "^result: " "$tmp/a.txt" || fail "no result line: $(cat "$tmp/a.txt")"
grep -q "^panda: [0-9]* control steps" "$tmp/a.txt" || fail "no panda line: $(cat "$tmp/a.txt")"
python3 - "$tmp/a" <<'EOF' || fail "plan.json / frames not as expected: $(cat "$tmp/a.txt")"
import json, os, sys
out = sys.argv[1]
j = json.load(open(os.path.join(out, "plan.json")))
assert j["executor"] == "panda", j["executor"]
assert j["steps"], "no steps"
modes = {"", "no grasp", "no ik", "collision", "drop", "timeout", "placement"}
executed = 0
for s in j["steps"]:
    assert "failure_mode" in s, s.keys()
    assert s["failure_mode"] in modes or s["object"] < 0, s["failure_mode"]
    assert (s["failure_mode"] == "") == s["executed"] or s["object"] < 0, s
    executed += s["executed"]
assert sum(j["result"]["failure_modes"].values()) <= j["result"]["failed_executions"], j["result"]["failure_modes"]
assert j["panda"]["control_steps"] > 0, j["panda"]
assert isinstance(j["panda"]["guarded_releases"], int), j["panda"]
# Frames: for every step that reached the executor, step-NN-MMM.png, at most 20 per step.
frames = sorted(os.listdir(os.path.join(out, "frames")))
reached = [i + 1 for i, s in enumerate(j["steps"]) if s["object"] >= 0]
for n in reached:
    mine = [f for f in frames if f.startswith("step-%02d-" % n)]
    assert 1 <= len(mine) <= 20, (n, mine)
    assert os.path.getsize(os.path.join(out, "frames", mine[0])) > 1000
assert len(frames) == sum(1 for f in frames if f.endswith(".png"))
EOF

# The executor from the config (and no frames without pictures); teleport stays the default.
"$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/b" --config "$cfg" -q \
  --no-pictures executor=panda "${small[@]}" >"$tmp/b.txt" 2>&1 || fail "executor=panda: $(cat "$tmp/b.txt")"
grep -q "executor panda" "$tmp/b.txt" || fail "config key executor ignored: $(cat "$tmp/b.txt")"
[[ ! -e "$tmp/b/frames" ]] || fail "--no-pictures wrote frames"
"$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/c" --config "$cfg" -q \
  --no-pictures "${small[@]}" >"$tmp/c.txt" 2>&1 || fail "teleport plan: $(cat "$tmp/c.txt")"
grep -q "executor teleport" "$tmp/c.txt" || fail "teleport is not the default: $(cat "$tmp/c.txt")"

msg=$("$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/x" --config "$cfg" -q \
  executor=robot 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "executor=robot: exit $rc: $msg"
grep -q "executor" <<<"$msg" || fail "error does not name the key: $msg"
msg=$("$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/x" --config "$cfg" -q \
  panda.max_placemnts=3 2>&1); rc=$?
[[ $rc -eq 2 ]] || fail "panda.max_placemnts: exit $rc: $msg"
grep -q "panda.max_placemnts" <<<"$msg" || fail "error does not name the key: $msg"
"$nerp" plan "${models[@]}" --scene "$tmp/scene.yaml" --out "$tmp/x" -q --executor robot \
  >/dev/null 2>&1 && fail "--executor robot accepted"

"$nerp" bench mppi --collision "$root/models/default/collision" --moves 2 -q \
  >"$tmp/bench.txt" 2>&1 || fail "bench mppi failed: $(cat "$tmp/bench.txt")"
for w in "GEMM peak" "control step: median" "steps/s" "net pairs per control step"; do
  grep -q "$w" "$tmp/bench.txt" || fail "bench mppi lacks '$w': $(cat "$tmp/bench.txt")"
done
echo "plan_panda: ok"
