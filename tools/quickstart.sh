#!/usr/bin/env bash
# Quick start, step 1: install what is missing (apt), build Release with native code generation,
# and run nerp's newest end-to-end job on its defaults: the training-step benchmark, then a small
# dataset (200 problems) and a short training run on it, into runs/quickstart-<time>/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
out="runs/quickstart-$(date +%Y%m%d-%H%M%S)"
echo "== nerp bench train-step (batch 64, 5 objects)"
build/tools/nerp bench train-step
echo "== nerp datagen: 200 problems -> $out/data"
build/tools/nerp datagen --config configs/datagen.yaml --out "$out/data" --problems 200 --jobs 2
echo "== nerp train: 5 epochs -> $out/train (see metrics.csv and curves.png there)"
build/tools/nerp train --config configs/train/nerp.yaml --data "$out/data" --out "$out/train" \
  train.epochs=5 train.val_every=100
echo "== nerp render: problem 0 -> $out/render"
build/tools/nerp render --data "$out/data" --problem 0 --out "$out/render"
echo "done: $out"
