#pragma once
// Samples -> one batched forward pass: the graph batch, the node features and the targets.
#include <vector>

#include "core/rng.h"
#include "nn/nerp_model.h"
#include "train/core_sample.h"

namespace nerp::train {

struct CoreBatch {
  nn::GraphBatch graphs;
  Mat x;                           // (num_nodes, 6)
  nn::NerpTargets<float> targets;  // one expert step per graph
};

// requires: samples non-empty, each with nodes (n >= 1, 6) and selected in [0, n).
CoreBatch collate(const std::vector<const CoreSample*>& samples);

// Extra goal-net rows (docs/design.md §6.4): perturbed δ labelled by their distance to the
// target. Expert storage moves are the paper's only negatives, and they are far from
// the goal; perturbed goal moves teach r_Ψ how close to the target counts as reaching it, which
// is what the planner asks of it when it ranks dropout proposals.
struct GoalNegativeOptions {
  int count = 0;                  // rows per goal-move graph; 0 = off (the paper's setup)
  double scale = 0.03;            // metres: ε ~ N(0, scale²) in x and y (z unchanged)
  double positive_radius = 0.01;  // metres: label 1 when ||ε|| <= this, else 0

  void validate() const;  // throws nerp::Error naming the data.* key
};

// For every graph of `batch` whose target is a goal move: `count` rows δ̄ + ε with labels, in
// batch.targets.extra_* (graph order, then draw order). Draws only from `rng`.
void add_goal_negatives(CoreBatch& batch, const GoalNegativeOptions& options, Rng& rng);

}  // namespace nerp::train
