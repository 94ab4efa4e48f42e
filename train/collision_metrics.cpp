#include "train/collision_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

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

GapReference observed_gap_reference(const PairSet& set, std::size_t count) {
  NERP_CHECK(count <= set.size(), "observed_gap_reference: " + std::to_string(count) +
                                      " pairs asked of " + std::to_string(set.size()));
  GapReference ref;
  if (count == 0) return ref;
  std::vector<double> gap(count);  // metres, smallest point-to-point distance
  for (std::size_t i = 0; i < count; ++i) {
    const MatT<float> moved = set.moved_cloud(set.pairs[i]);  // (P, 3)
    const auto other = set.cloud(set.pairs[i].other);         // (P, 3)
    float best = std::numeric_limits<float>::infinity();
    for (Index a = 0; a < moved.rows(); ++a)
      best = std::min(best, (other.rowwise() - moved.row(a)).rowwise().squaredNorm().minCoeff());
    gap[i] = std::sqrt(static_cast<double>(best));
  }
  // Accuracy of "gap < cut" at every cut between sorted gaps: one sweep.
  std::vector<std::size_t> by_gap(count);
  std::iota(by_gap.begin(), by_gap.end(), 0);
  std::sort(by_gap.begin(), by_gap.end(),
            [&](std::size_t a, std::size_t b) { return gap[a] < gap[b]; });
  std::int64_t free_total = 0;
  for (std::size_t i = 0; i < count; ++i) free_total += !set.pairs[i].collides;
  // cut below every gap: all predicted free
  std::int64_t right = free_total, best_right = right;
  double best_cut = gap[by_gap[0]] - 1e-6;
  for (std::size_t k = 0; k < count; ++k) {
    right += set.pairs[by_gap[k]].collides ? 1 : -1;  // pair k moves to "collides"
    if (right > best_right && (k + 1 == count || gap[by_gap[k + 1]] > gap[by_gap[k]])) {
      best_right = right;
      best_cut =
          k + 1 == count ? gap[by_gap[k]] + 1e-6 : 0.5 * (gap[by_gap[k]] + gap[by_gap[k + 1]]);
    }
  }
  ref.cut = best_cut;
  // As logits for collision_metrics at threshold 0.5 (logit cut 0): x = cut - gap, > 0 collides.
  std::vector<double> x(count);
  for (std::size_t i = 0; i < count; ++i) x[i] = best_cut - gap[i];
  ref.metrics = collision_metrics(x, set, 0.5);
  ref.metrics.loss = 0;
  return ref;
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
