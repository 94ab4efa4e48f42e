#pragma once
// Synchronous data parallelism over MPI ranks for the core trainer (issue 20; docs/design.md
// §16). Each rank takes a contiguous share of the global batch, computes its part of eq. 9 (a
// loss whose shares sum to the global batch's: nn::BatchShare), and the gradients are summed
// with MPI_Allreduce, so every rank applies the same Adagrad step to the same weights. The
// global batch, its order and its random draws do not depend on the number of ranks, so a
// checkpoint from N ranks resumes on M; the sums' order does, so runs with different N agree
// within float round-off, and runs with the same N agree in every byte.
#include <cstddef>
#include <vector>

#include "nn/module.h"
#include "nn/nerp_model.h"
#include "train/core_sample.h"

namespace nerp::train {

// This rank's samples [first, last) of a global batch of `batch` samples: rank r of N takes
// [r * batch / N, (r + 1) * batch / N).
struct RankShare {
  std::size_t first = 0, last = 0;
};
RankShare rank_share(std::size_t batch);

// What nn::NerpModel::loss needs to know of the global batch `global` (its samples in order)
// for the share [share.first, share.last): the counts behind eq. 9's means, with eq. 6's
// storage weight and `goal_negatives` extra goal rows per goal move.
nn::BatchShare batch_share(const std::vector<const CoreSample*>& global, RankShare share,
                           double storage_delta_weight, int goal_negatives);
// The goal moves of `global` before and after the share (add_goal_negatives' skipped draws).
std::pair<Index, Index> goal_moves_around(const std::vector<const CoreSample*>& global,
                                          RankShare share);

// Sums every parameter's gradient over the ranks in place, and `extra` (the loss parts, a stop
// flag) with them, in one MPI_Allreduce. A parameter that no rank has a gradient for keeps
// none (Adagrad skips it, as in one process). One rank: nothing changes.
void allreduce_gradients(const std::vector<nn::NamedParameter<float>>& params,
                         std::vector<float>& extra);

// The ranks hold the same weights: throws nerp::Error on every rank otherwise (a check at each
// checkpoint that the allreduce gave every rank the same sums).
void check_same_weights(const std::vector<nn::NamedParameter<float>>& params);

}  // namespace nerp::train
