#include "train/collision_metrics.h"

#include <algorithm>
#include <cmath>

#include "autograd/variable.h"
#include "core/error.h"
#include "train/collision_batch.h"
#include "train/metrics.h"

namespace nerp::train {

CollisionMetrics collision_metrics(const std::vector<double>& logits, const PairSet& set,
                                   double threshold) {
  NERP_CHECK(logits.size() <= set.size(), "collision_metrics: " + std::to_string(logits.size()) +
                                              " logits for " + std::to_string(set.size()) +
                                              " pairs");
  NERP_CHECK(threshold > 0 && threshold < 1,
             "collision_metrics: threshold must be in (0, 1), got " + std::to_string(threshold));
  CollisionMetrics m;
  if (logits.empty()) return m;
  // sigmoid(x) > t  <=>  x > logit(t)
  const double cut = std::log(threshold / (1 - threshold));
  std::vector<int> labels;
  std::int64_t correct = 0, tp = 0, predicted = 0, right[3] = {0, 0, 0}, count[3] = {0, 0, 0};
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const CollisionPair& p = set.pairs[i];
    const double x = logits[i];
    const int y = p.collides ? 1 : 0;
    labels.push_back(y);
    m.loss += std::max(x, 0.0) - x * y + std::log1p(std::exp(-std::abs(x)));
    const int pred = x > cut ? 1 : 0;
    correct += pred == y;
    tp += pred && y;
    predicted += pred;
    m.colliding += y;
    const double d = std::abs(p.distance);
    const int bin = d < kNearContact ? 0 : d < kFarFromContact ? 1 : 2;
    count[bin] += 1;
    right[bin] += pred == y;
  }
  const auto n = static_cast<double>(logits.size());
  auto ratio = [](std::int64_t a, std::int64_t b) {
    return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  m.pairs = static_cast<std::int64_t>(logits.size());
  m.loss /= n;
  m.accuracy = ratio(correct, m.pairs);
  m.precision = ratio(tp, predicted);
  m.recall = ratio(tp, m.colliding);
  m.auc = roc_auc(logits, labels);
  m.near = count[0];
  m.mid = count[1];
  m.far = count[2];
  m.acc_near = ratio(right[0], count[0]);
  m.acc_mid = ratio(right[1], count[1]);
  m.acc_far = ratio(right[2], count[2]);
  return m;
}

std::vector<double> collision_logits(const nn::CollisionNet<float>& net, const PairSet& set,
                                     std::size_t count, int num_points, int batch,
                                     const Rng& base) {
  NERP_CHECK(batch >= 1, "collision_logits: batch must be >= 1");
  NERP_CHECK(count <= set.size(), "collision_logits: " + std::to_string(count) + " of " +
                                      std::to_string(set.size()) + " pairs");
  ag::NoGradGuard no_grad;
  std::vector<double> out;
  out.reserve(count);
  for (std::size_t start = 0; start < count; start += static_cast<std::size_t>(batch)) {
    std::vector<std::size_t> idx;
    std::vector<std::uint64_t> keys;
    for (std::size_t i = start; i < std::min(count, start + static_cast<std::size_t>(batch)); ++i) {
      idx.push_back(i);
      keys.push_back(i);
    }
    // A copy: value() refers into the forward's node, which the temporary Var alone owns
    // (no graph under NoGradGuard), so a reference would dangle past this statement.
    const MatT<float> logits = net.forward(collision_batch(set, idx, keys, num_points, base, false,
                                                           net.config().gap_feature))
                                   .value();  // (B, 1)
    for (Index k = 0; k < logits.rows(); ++k) out.push_back(logits(k, 0));
  }
  return out;
}

}  // namespace nerp::train
