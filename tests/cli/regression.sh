#!/usr/bin/env bash
# End-to-end regression of the shipped planner: the shipped models (models/default) and the
# shipped planner settings (configs/eval/table1.yaml's `nerp` row, which inherits
# configs/plan/nerp.yaml) on a few small generated problems must solve them; the same run with
# the core net's weights negated (a broken net) must not do as well, so the assertion is one a
# broken net fails.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/eval/objects-5" -q \
  --problems 4 scene.num_objects=3 >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"

# The broken net: every weight of the shipped core model with its sign flipped (F16: bit 15).
mkdir -p "$tmp/broken"
cp "$root/models/default/core/config.yaml" "$tmp/broken/"
python3 - "$root/models/default/core/model.safetensors" "$tmp/broken/model.safetensors" <<'PY' ||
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
  fail "could not write the broken model"

run() {  # run OUT MODEL
  "$nerp" eval --config "$root/configs/eval/table1.yaml" --out "$1" -q --jobs 2 runs="$tmp" \
    problems=4 seeds=[1] only=[nerp] methods.nerp.model="$2" \
    methods.nerp.collision="$root/models/default/collision" >"$1.log" 2>&1 ||
    fail "eval with $2 failed: $(cat "$1.log")"
}
successes() {  # successes RUN: episodes solved at the 5 mm radius
  python3 -c 'import json,sys; print(sum(json.loads(l)["success"][0] for l in open(sys.argv[1])))' \
    "$1/episodes.jsonl"
}
run "$tmp/shipped" "$root/models/default/core"
run "$tmp/broken-run" "$tmp/broken"
good=$(successes "$tmp/shipped")
bad=$(successes "$tmp/broken-run")
[[ $good -ge 3 ]] || fail "the shipped planner solved $good of 4 three-object problems at 5 mm (expected >= 3): $(cat "$tmp/shipped/results.md")"
[[ $bad -lt $good ]] || fail "a broken core net solved $bad of 4, as many as the shipped one ($good): the check cannot tell"
echo "regression: shipped $good/4, broken net $bad/4"
