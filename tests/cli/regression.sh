#!/usr/bin/env bash
# End-to-end regression of the shipped planner: the shipped models (models/default) and the
# shipped planner settings (configs/eval/table1.yaml's `nerp` row, which inherits
# configs/plan/nerp.yaml) on a few small generated problems must solve them; the same run with
# the core net's weights negated (a broken net) must not do as well, so the assertion is one a
# broken net fails. The same for the paper's Algorithm 1 (table1's `nerp_paper` row, paper
# mode) with its nets, models/paper-mode/core.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/eval/objects-5" -q \
  --problems 4 scene.num_objects=3 >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"

# A broken net: every weight of a core model with its sign flipped (F16: bit 15).
break_model() {  # break_model MODEL_DIR OUT_DIR
  mkdir -p "$2"
  cp "$1/config.yaml" "$2/"
  python3 - "$1/model.safetensors" "$2/model.safetensors" <<'PY' ||
import json, struct, sys
raw = open(sys.argv[1], "rb").read()
n = struct.unpack("<Q", raw[:8])[0]
header = json.loads(raw[8:8 + n])
data = bytearray(raw[8 + n:])
for name, t in header.items():
    if name == "__metadata__":
        continue
    assert t["dtype"] == "F16", (name, t["dtype"])
    lo, hi = t["data_offsets"]
    for i in range(lo + 1, hi, 2):  # little endian: the sign bit is in the high byte
        data[i] ^= 0x80
open(sys.argv[2], "wb").write(raw[:8 + n] + bytes(data))
PY
    fail "could not write the broken model of $1"
}
break_model "$root/models/default/core" "$tmp/broken"
break_model "$root/models/paper-mode/core" "$tmp/broken-paper"

run() {  # run OUT MODEL [METHOD]
  local method="${3:-nerp}"
  "$nerp" eval --config "$root/configs/eval/table1.yaml" --out "$1" -q --jobs 2 runs="$tmp" \
    problems=4 seeds=[1] only=[$method] methods.$method.model="$2" \
    methods.$method.collision="$root/models/default/collision" >"$1.log" 2>&1 ||
    fail "eval with $2 failed: $(cat "$1.log")"
}
successes() {  # successes RUN [RADIUS_INDEX]: episodes solved at 5 mm (0), 1 cm (1) or 2 cm (2)
  python3 -c 'import json,sys; print(sum(json.loads(l)["success"][int(sys.argv[2])]
                                       for l in open(sys.argv[1])))' "$1/episodes.jsonl" "${2:-0}"
}
run "$tmp/shipped" "$root/models/default/core"
run "$tmp/broken-run" "$tmp/broken"
good=$(successes "$tmp/shipped")
bad=$(successes "$tmp/broken-run")
[[ $good -ge 3 ]] || fail "the shipped planner solved $good of 4 three-object problems at 5 mm (expected >= 3): $(cat "$tmp/shipped/results.md")"
[[ $bad -lt $good ]] || fail "a broken core net solved $bad of 4, as many as the shipped one ($good): the check cannot tell"

# The paper's planner with its nets: judged at 1 cm (on 50 five-object validation problems it
# solved 72% at 5 mm and 86% at 1 cm; README "The networks, measured").
run "$tmp/paper" "$root/models/paper-mode/core" nerp_paper
run "$tmp/paper-broken" "$tmp/broken-paper" nerp_paper
pgood=$(successes "$tmp/paper" 1)
pbad=$(successes "$tmp/paper-broken" 1)
[[ $pgood -ge 3 ]] || fail "the paper's planner solved $pgood of 4 three-object problems at 1 cm (expected >= 3): $(cat "$tmp/paper/results.md")"
[[ $pbad -lt $pgood ]] || fail "a broken paper-mode net solved $pbad of 4, as many as its nets ($pgood): the check cannot tell"
echo "regression: shipped $good/4, broken net $bad/4; paper mode $pgood/4 at 1 cm, broken $pbad/4"
