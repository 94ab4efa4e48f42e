#!/usr/bin/env bash
# Quick start, step 1: install what is missing (apt), build Release with native code generation,
# and run nerp's newest end-to-end job on its defaults (for now: the training-step benchmark).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh
echo "== nerp bench train-step (batch 64, 5 objects)"
build/tools/nerp bench train-step
