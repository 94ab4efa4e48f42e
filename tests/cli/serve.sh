#!/usr/bin/env bash
# nerp serve end to end (docs/design.md §15): a session over HTTP with frames rendered by
# `nerp render --frames`, sent as multipart PNGs and as a folder name; the loop's bookkeeping
# (an unreported action is refused, a report goes on); two sessions stepping at once give the
# actions they give alone; malformed JSON, a bad frame, an oversized body, an unknown session
# or route get 400/413/404 with a JSON message; the server keeps serving after each and stops
# cleanly on SIGINT.
source "$(dirname "$0")/../support/cli.bash" "$@"

"$nerp" datagen --config "$root/configs/datagen-val.yaml" --out "$tmp/data" -q --problems 2 \
  scene.num_objects=3 >"$tmp/log" 2>&1 || fail "datagen: $(cat "$tmp/log")"
for p in 0 1; do
  "$nerp" render --data "$tmp/data" --problem $p --out "$tmp/fr$p" --frames >"$tmp/log" 2>&1 ||
    fail "render --frames: $(cat "$tmp/log")"
done

"$nerp" serve --model "$root/models/default/core" --collision "$root/models/default/collision" \
  --config "$root/configs/plan/nerp.yaml" --port 0 --max-body-mb 2 >"$tmp/serve.log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null; rm -rf "$tmp"' EXIT
for _ in $(seq 100); do
  grep -q "listening on" "$tmp/serve.log" && break
  kill -0 $pid 2>/dev/null || fail "serve exited: $(cat "$tmp/serve.log")"
  sleep 0.1
done
port=$(grep -o "127.0.0.1:[0-9]*" "$tmp/serve.log" | cut -d: -f2)
[[ -n "$port" ]] || fail "no port printed: $(cat "$tmp/serve.log")"

python3 - "$port" "$tmp" <<'PY' || fail "client checks failed (server log: $(cat "$tmp/serve.log"))"
import json, sys, threading, urllib.request, uuid
port, tmp = sys.argv[1], sys.argv[2]
base = f"http://127.0.0.1:{port}"

def call(method, path, body=None, ctype=None):
    req = urllib.request.Request(base + path, data=body, method=method)
    if ctype:
        req.add_header("Content-Type", ctype)
    try:
        with urllib.request.urlopen(req) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())

def multipart(frame, last=None):
    b = uuid.uuid4().hex
    parts = []
    for name, f in (("color", "color.png"), ("depth", "depth.png"), ("camera", "camera.json")):
        data = open(f"{frame}/{f}", "rb").read()
        parts.append(f'--{b}\r\nContent-Disposition: form-data; name="{name}"; '
                     f'filename="{f}"\r\n\r\n'.encode() + data + b"\r\n")
    if last:
        parts.append(f'--{b}\r\nContent-Disposition: form-data; name="last_execution"\r\n\r\n'
                     f'{last}\r\n'.encode())
    return b"".join(parts) + f"--{b}--\r\n".encode(), f"multipart/form-data; boundary={b}"

def as_json(d):
    return json.dumps(d).encode(), "application/json"

s, h = call("GET", "/health")
assert s == 200 and h["status"] == "ok" and h["sessions"] == 0, (s, h)

# A session by upload; its first step; an unreported action is refused; a report goes on.
s, c = call("POST", "/sessions", *multipart(f"{tmp}/fr0/target"))
assert s == 201 and c["target_segments"] == 3 and c["table"]["size_x"] > 0.2, (s, c)
sid = c["session"]
s, a = call("POST", f"/sessions/{sid}/step", *multipart(f"{tmp}/fr0/initial"))
assert s == 200 and a["status"] == "move" and a["session"] == sid, (s, a)
assert set(a["delta"]) == {"table", "camera", "base"}
s, e = call("POST", f"/sessions/{sid}/step", *multipart(f"{tmp}/fr0/initial"))
assert s == 400 and "has no report" in e["error"], (s, e)
s, b = call("POST", f"/sessions/{sid}/step",
            *as_json({"frame": f"{tmp}/fr0/initial", "last_execution": "failed"}))
assert s == 200 and b["decision"] == 1 and b["horizon_left"] == 6, (s, b)

# Two sessions at once give the actions they give alone (same frames, same seed).
def first_action(target, current, out, k):
    s, c = call("POST", "/sessions", *as_json({"frame": target}))
    assert s == 201, (s, c)
    s, a = call("POST", f"/sessions/{c['session']}/step", *multipart(current))
    assert s == 200, (s, a)
    a.pop("timing_s"); a.pop("session")
    out[k] = a
alone, together = {}, {}
for k in (0, 1):
    first_action(f"{tmp}/fr{k}/target", f"{tmp}/fr{k}/initial", alone, k)
ts = [threading.Thread(target=first_action,
                       args=(f"{tmp}/fr{k}/target", f"{tmp}/fr{k}/initial", together, k))
      for k in (0, 1)]
[t.start() for t in ts]
[t.join() for t in ts]
assert alone == together, "concurrent sessions changed the actions"

# Errors: JSON messages, and the server goes on.
s, e = call("POST", "/sessions", b"{not json", "application/json")
assert s == 400 and "JSON" in e["error"], (s, e)
body, ctype = multipart(f"{tmp}/fr0/target")
s, e = call("POST", "/sessions", body.replace(b"\x89PNG", b"\x00PNG", 1), ctype)
assert s == 400 and "request part 'color'" in e["error"], (s, e)
s, e = call("POST", "/sessions", *as_json({"frame": f"{tmp}/no-such-frame"}))
assert s == 400 and "no-such-frame" in e["error"], (s, e)
s, e = call("POST", "/sessions", *as_json({"target": "x"}))
assert s == 400 and "frame" in e["error"], (s, e)
s, e = call("POST", "/sessions", b"x" * (3 << 20), "application/octet-stream")
assert s == 413, (s, e)
s, e = call("POST", "/sessions/999/step", *multipart(f"{tmp}/fr0/initial"))
assert s == 404 and "999" in e["error"], (s, e)
s, e = call("GET", "/nothing")
assert s == 404 and "/nothing" in e["error"], (s, e)
s, e = call("POST", f"/sessions/{sid}/step", *as_json({"frame": f"{tmp}/fr0/initial",
                                                     "last_execution": "maybe"}))
assert s == 400 and "maybe" in e["error"], (s, e)
s, d = call("DELETE", f"/sessions/{sid}")
assert s == 200 and d["deleted"] == sid
s, e = call("DELETE", f"/sessions/{sid}")
assert s == 404, (s, e)
s, h = call("GET", "/health")
assert s == 200 and h["sessions"] == 4, h
PY

kill -INT $pid
for _ in $(seq 50); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -0 $pid 2>/dev/null && fail "serve did not stop on SIGINT"
wait $pid || fail "serve exited with $? on SIGINT: $(cat "$tmp/serve.log")"
grep -q "nerp serve: stopped" "$tmp/serve.log" || fail "no clean stop: $(cat "$tmp/serve.log")"
# Bad options are refused before listening.
out=$("$nerp" serve --model "$root/models/default/core" --collision "$root/models/default/collision" \
  --config "$root/configs/plan/nerp.yaml" --workers 0 2>&1)
[[ $? -eq 2 && "$out" == *"--workers"* ]] || fail "--workers 0 accepted: $out"
echo "ok"
