#include "train/metrics.h"

#include <algorithm>
#include <numeric>

#include "train/collate.h"

namespace nerp::train {

double roc_auc(const std::vector<double>& scores, const std::vector<int>& labels) {
  NERP_CHECK(scores.size() == labels.size(), "roc_auc: " + std::to_string(scores.size()) +
                                                 " scores but " + std::to_string(labels.size()) +
                                                 " labels");
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return scores[a] < scores[b]; });
  // Average ranks over ties, then U = (sum of positive ranks) - P (P + 1) / 2.
  double pos_rank_sum = 0;
  std::int64_t pos = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && scores[order[j]] == scores[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k)
      if (labels[order[k]]) {
        pos_rank_sum += rank;
        ++pos;
      }
    i = j;
  }
  const std::int64_t neg = static_cast<std::int64_t>(scores.size()) - pos;
  if (pos == 0 || neg == 0) return 0.5;
  return (pos_rank_sum - 0.5 * static_cast<double>(pos) * static_cast<double>(pos + 1)) /
         (static_cast<double>(pos) * static_cast<double>(neg));
}

CoreMetrics evaluate(nn::NerpModel<float>& model, const std::vector<CoreSample>& samples, int batch,
                     const StorageTargetOptions& storage) {
  NERP_CHECK(batch >= 1, "evaluate: batch must be >= 1");
  CoreMetrics m;
  if (samples.empty()) return m;
  const bool was_training = model.is_training();
  model.eval();
  ag::NoGradGuard no_grad;
  Rng unused(0);
  std::vector<double> goal_scores;
  std::vector<int> goal_labels;
  double err_goal = 0, err_storage = 0;
  std::int64_t n_goal = 0, n_storage = 0, top1 = 0;
  for (std::size_t start = 0; start < samples.size(); start += batch) {
    std::vector<const CoreSample*> part;
    for (std::size_t i = start; i < std::min(samples.size(), start + batch); ++i)
      part.push_back(&samples[i]);
    const CoreBatch b = collate(part, storage);
    const ag::Var<float> x(model_input(b, model.config()));
    const auto loss = model.loss(b.graphs, x, b.targets, unused);
    const double w = static_cast<double>(part.size());
    m.loss += w * loss.total.item();
    m.selector_loss += w * loss.selector.item();
    m.delta_loss += w * loss.delta.item();
    m.goal_loss += w * loss.goal.item();
    const Mat& logits = loss.selector_logits.value();
    for (std::int32_t g = 0; g < b.graphs.num_graphs(); ++g) {
      Index best = 0;
      logits.middleRows(b.graphs.node_offset[g], b.graphs.graph_size(g)).col(0).maxCoeff(&best);
      top1 += best == b.targets.selected[g];
    }
    const Mat& delta = loss.delta_pred.value();
    const Mat& goal = loss.goal_logits.value();
    for (Index g = 0; g < delta.rows(); ++g) {
      const double err = (delta.row(g) - loss.delta_target.row(g)).norm();
      const bool is_goal = b.targets.goal(g, 0) > 0.5f;
      (is_goal ? err_goal : err_storage) += err;
      ++(is_goal ? n_goal : n_storage);
      goal_scores.push_back(goal(g, 0));
      goal_labels.push_back(is_goal);
    }
  }
  const double n = static_cast<double>(samples.size());
  m.samples = static_cast<std::int64_t>(samples.size());
  m.loss /= n;
  m.selector_loss /= n;
  m.delta_loss /= n;
  m.goal_loss /= n;
  m.selector_top1 = static_cast<double>(top1) / n;
  m.delta_error_goal = n_goal ? err_goal / static_cast<double>(n_goal) : 0;
  m.delta_error_storage = n_storage ? err_storage / static_cast<double>(n_storage) : 0;
  m.goal_auc = roc_auc(goal_scores, goal_labels);
  model.train(was_training);
  return m;
}

}  // namespace nerp::train
