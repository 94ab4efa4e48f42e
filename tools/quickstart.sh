#!/usr/bin/env bash
# Quick start, step 1: install what is missing (apt), build Release with native code generation,
# and run nerp's main job on its defaults: the NeRP planner (Algorithm 1) with the shipped model
# (models/default: core nets + collision net) on an unseen 5-object problem, executed in the
# simulator (teleport executor), leaving per-step pictures and a JSON log in
# runs/quickstart-<time>/plan/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
out="runs/quickstart-$(date +%Y%m%d-%H%M%S)"
echo "== nerp datagen: 3 unseen 5-object problems (evaluation seed 1000) -> $out/problems"
build/tools/nerp datagen --config configs/datagen-eval.yaml --out "$out/problems" --problems 3 \
  --jobs 2 --quiet
echo "== nerp plan: problem 0 with models/default -> $out/plan"
build/tools/nerp plan --model models/default/core --collision models/default/collision \
  --config configs/plan/nerp.yaml --data "$out/problems" --problem 0 --out "$out/plan"
echo "done: pictures (step-NN.png, episode.png) and plan.json in $out/plan"
