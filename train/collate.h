#pragma once
// Samples -> one batched forward pass: the graph batch, the node features and the targets.
#include <vector>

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

}  // namespace nerp::train
