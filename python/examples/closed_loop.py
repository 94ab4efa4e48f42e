#!/usr/bin/env python3
"""A closed loop through nerp's public Python interface: nerp.Env renders the current view,
nerp.Planner decides, the env carries the move out, until the planner stops or the budget is
spent; then the env judges success as `nerp eval` does. Prints one line per problem and a
summary (success per radius, with Wilson 95% intervals), and writes --out as JSON.

  PYTHONPATH=build/python /usr/bin/python3 python/examples/closed_loop.py \\
      --data runs/eval/objects-5 --problems 50 --out runs/closed-loop.json
"""
import argparse
import json
import math
import sys
import time

import nerp


def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * (c - h), 100 * (c + h))


def episode(planner, data, problem, config, overrides, max_decisions):
    env = nerp.Env(data, problem, config=config, overrides=overrides)
    t = env.target()
    s = planner.start(t["rgb"], t["depth"], t["camera"])
    last, actions, failed, end = None, 0, 0, "decisions"
    for _ in range(max_decisions):
        o = env.observe()
        a = s.step(o["rgb"], o["depth"], last_ok=last, camera=o["camera"])
        if a["status"] == "stop":
            end = a["reason"]
            break
        if a["status"] != "move":
            last = None
            continue
        last = env.execute(a)
        actions += 1
        failed += not last
    r = env.success()
    return {"problem": problem, "within": {str(k): v for k, v in r["within"].items()},
            "max_error": r["max_error"], "actions": actions, "failed": failed, "end": end}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, help="dataset folder (nerp datagen)")
    ap.add_argument("--problems", type=int, default=50, help="the first N problems")
    ap.add_argument("--model", default="models/default/core")
    ap.add_argument("--collision", default="models/default/collision")
    ap.add_argument("--config", default="configs/plan/nerp.yaml")
    ap.add_argument("--out", help="JSON file for the episodes and the summary")
    ap.add_argument("overrides", nargs="*", help="config overrides key.sub=value")
    a = ap.parse_args()
    planner = nerp.Planner(a.model, a.collision, a.config, a.overrides)
    n = min(a.problems, len(nerp.Dataset(a.data)))
    episodes, t0 = [], time.time()
    for i in range(n):
        e = episode(planner, a.data, i, a.config, a.overrides, 60)
        episodes.append(e)
        print(f"problem {i:3d}: {e['end']}, {e['actions']} actions ({e['failed']} failed), "
              f"max error {e['max_error']:.4f} m, success "
              + ", ".join(f"{float(k) * 1000:g} mm {'yes' if v else 'no'}"
                          for k, v in e["within"].items()), flush=True)
    summary = {"problems": n, "seconds": time.time() - t0, "nerp_version": nerp.__version__}
    for r in episodes[0]["within"] if episodes else []:
        k = sum(e["within"][r] for e in episodes)
        lo, hi = wilson(k, n)
        summary[f"success_{float(r) * 1000:g}mm"] = {"percent": 100 * k / n, "wilson95": [lo, hi]}
        print(f"success at {float(r) * 1000:g} mm: {k}/{n} = {100 * k / n:.1f}% "
              f"(95% interval {lo:.1f}-{hi:.1f})")
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"summary": summary, "episodes": episodes}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
