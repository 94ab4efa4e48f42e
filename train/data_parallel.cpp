#include "train/data_parallel.h"

#include <cstring>
#include <string>

#include "core/distributed.h"
#include "sim/sha256.h"

namespace nerp::train {

RankShare rank_share(std::size_t batch) {
  const auto r = static_cast<std::size_t>(dist::rank()), n = static_cast<std::size_t>(dist::size());
  return {r * batch / n, (r + 1) * batch / n};
}

nn::BatchShare batch_share(const std::vector<const CoreSample*>& global, RankShare share,
                           double storage_delta_weight, int goal_negatives) {
  nn::BatchShare s;
  s.graphs_before = static_cast<std::int32_t>(share.first);
  s.graphs_total = static_cast<std::int32_t>(global.size());
  std::int32_t goal_moves = 0;
  for (const CoreSample* x : global) {
    const bool goal = x->goal > 0.5f;
    goal_moves += goal ? 1 : 0;
    s.delta_weight_total += goal ? 1.0 : storage_delta_weight;
  }
  s.goal_rows_total = s.graphs_total + goal_moves * goal_negatives;
  return s;
}

std::pair<Index, Index> goal_moves_around(const std::vector<const CoreSample*>& global,
                                          RankShare share) {
  Index before = 0, after = 0;
  for (std::size_t i = 0; i < global.size(); ++i) {
    if (!(global[i]->goal > 0.5f)) continue;
    if (i < share.first) ++before;
    if (i >= share.last) ++after;
  }
  return {before, after};
}

void allreduce_gradients(const std::vector<nn::NamedParameter<float>>& params,
                         std::vector<float>& extra) {
  if (dist::size() == 1) return;
  std::size_t total = extra.size() + params.size();  // + one "has a gradient" count per parameter
  for (const auto& p : params) total += static_cast<std::size_t>(p.var->value().size());
  std::vector<float> buf(total, 0.0f);
  std::size_t at = 0;
  for (const auto& p : params) {
    const auto size = static_cast<std::size_t>(p.var->value().size());
    if (p.var->has_grad()) {
      std::memcpy(buf.data() + at, p.var->grad().data(), size * sizeof(float));
      buf[at + size] = 1.0f;
    }
    at += size + 1;
  }
  std::memcpy(buf.data() + at, extra.data(), extra.size() * sizeof(float));
  dist::allreduce_sum(buf.data(), buf.size());
  at = 0;
  for (const auto& p : params) {
    const Index rows = p.var->value().rows(), cols = p.var->value().cols();
    const auto size = static_cast<std::size_t>(rows * cols);
    if (buf[at + size] > 0.0f) {
      Mat& g = p.var->mutable_grad();
      g.resize(rows, cols);
      std::memcpy(g.data(), buf.data() + at, size * sizeof(float));
    } else {
      p.var->zero_grad();
    }
    at += size + 1;
  }
  std::memcpy(extra.data(), buf.data() + at, extra.size() * sizeof(float));
}

void check_same_weights(const std::vector<nn::NamedParameter<float>>& params) {
  if (dist::size() == 1) return;
  sim::Sha256 h;
  for (const auto& p : params)
    h.update(p.var->value().data(),
             static_cast<std::size_t>(p.var->value().size()) * sizeof(float));
  dist::check_same("the weights after the allreduce", h.hex_digest());
}

}  // namespace nerp::train
