#pragma once
// Validation metrics of the core model (issue 4): losses per head, selector top-1 accuracy,
// δ error for goal and for storage moves, goal-net ROC AUC.
#include <string>
#include <vector>

#include "nn/nerp_model.h"
#include "train/collate.h"
#include "train/core_sample.h"

namespace nerp::train {

struct CoreMetrics {
  double loss = 0, selector_loss = 0, delta_loss = 0, goal_loss = 0;  // means over samples
  double selector_top1 = 0;        // fraction of graphs whose highest score is the expert's pick
  double delta_error_goal = 0;     // mean ||δ̂ - δ̄|| (m) over goal moves (dropout off)
  double delta_error_storage = 0;  // ... over storage moves
  double goal_auc = 0;             // ROC AUC of r_Ψ(z_i, δ̄) against y_r (0.5 = chance)
  std::int64_t samples = 0;
};

// Evaluates in eval mode (dropout off), in batches of `batch`, without recording gradients.
// The model's train/eval mode is restored afterwards. `storage` as in training: the storage
// error is then the distance to the target the loss uses (0 on a free spot).
CoreMetrics evaluate(nn::NerpModel<float>& model, const std::vector<CoreSample>& samples, int batch,
                     const StorageTargetOptions& storage = {});

// Area under the ROC curve of `scores` for binary `labels` (Mann-Whitney U, ties count half).
// Returns 0.5 when one class is absent.
double roc_auc(const std::vector<double>& scores, const std::vector<int>& labels);

}  // namespace nerp::train
