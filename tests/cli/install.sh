#!/usr/bin/env bash
# nerp as a library (docs/design.md §15): `cmake --install` into a scratch prefix puts the nerp
# command, the libraries and headers, the CMake package, the shipped models and configs and the
# Python module there; the consumer project examples/plan_from_frames configures against the
# installed package (find_package(nerp), nerp::plan), builds, and plans one decision from two
# simulated camera frames; the installed command and Python module run.
source "$(dirname "$0")/../support/cli.bash" "$@"
build="$(cd "$(dirname "$nerp")/.." && pwd)"
prefix="$tmp/prefix"

cmake --install "$build" --prefix "$prefix" >"$tmp/log" 2>&1 || fail "install: $(tail "$tmp/log")"
for f in bin/nerp lib/libnerp_plan.a include/nerp/plan/frame_session.h \
  lib/cmake/nerp/nerpConfig.cmake share/nerp/models/default/core/model.safetensors \
  share/nerp/configs/plan/nerp.yaml lib/python3/dist-packages/nerp/__init__.py; do
  [[ -e "$prefix/$f" ]] || fail "install lacks $f"
done
"$prefix/bin/nerp" --version >/dev/null 2>&1 || fail "the installed nerp does not run"

cmake -S "$root/examples/plan_from_frames" -B "$tmp/ex" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$tmp/log" 2>&1 || fail "example configure: $(tail -20 "$tmp/log")"
cmake --build "$tmp/ex" -j2 >"$tmp/log" 2>&1 || fail "example build: $(tail -20 "$tmp/log")"

"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/data" -q --problems 1 \
  scene.num_objects=3 >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
"$nerp" render --data "$tmp/data" --problem 0 --out "$tmp/fr" --frames >"$tmp/log" 2>&1 ||
  fail "render --frames: $(cat "$tmp/log")"
share="$prefix/share/nerp"
"$tmp/ex/plan_from_frames" "$share/models/default/core" "$share/models/default/collision" \
  "$share/configs/plan/nerp.yaml" "$tmp/fr/initial" "$tmp/fr/target" >"$tmp/action.json" \
  2>"$tmp/log" || fail "the example failed: $(cat "$tmp/log")"
python3 - "$tmp/action.json" <<'PY' || fail "the example's action: $(head -c 400 "$tmp/action.json")"
import json, sys
a = json.load(open(sys.argv[1]))
assert a["status"] == "move" and set(a["delta"]) == {"table", "camera", "base"}, a["status"]
PY
# Its errors are clear too.
out=$("$tmp/ex/plan_from_frames" "$share/models/default/core" "$share/models/default/collision" \
  "$share/configs/plan/nerp.yaml" "$tmp/no-frame" "$tmp/fr/target" 2>&1)
[[ $? -eq 2 && "$out" == *"no-frame"* ]] || fail "a missing frame: $out"

PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
  "import nerp; nerp.Dataset('$tmp/data').problem(0)" >"$tmp/log" 2>&1 ||
  fail "the installed Python module: $(cat "$tmp/log")"
echo "ok"
