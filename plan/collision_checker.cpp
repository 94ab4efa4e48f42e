#include "plan/collision_checker.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "autograd/ops.h"
#include "core/error.h"

namespace nerp::plan {

CollisionNetPairModel::CollisionNetPairModel(const nn::CollisionNet<float>& net, int num_points)
    : net_(net), num_points_(num_points) {
  NERP_CHECK(num_points >= 1,
             "CollisionNetPairModel: num_points must be >= 1, got " + std::to_string(num_points));
}

int CollisionNetPairModel::input_points() const {
  return net_.config().gap_feature ? std::max(num_points_, nn::kGapCloudPoints) : num_points_;
}

std::vector<float> CollisionNetPairModel::probabilities(const std::vector<CloudPair>& pairs,
                                                        Rng& rng) const {
  if (pairs.empty()) return {};
  std::vector<nn::PointCloud<float>> inputs;
  inputs.reserve(pairs.size());
  for (const CloudPair& p : pairs)
    inputs.push_back(
        nn::collision_input<float>(p.moved, p.other, num_points_, rng, net_.config().gap_feature));
  const ag::NoGradGuard no_grad;
  const auto batch = nn::PointCloudBatch<float>::build(inputs);
  const Mat logits = net_.forward(batch).value();  // (M, 1)
  std::vector<float> out(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k)
    out[k] = 1.0f / (1.0f + std::exp(-logits(static_cast<Index>(k), 0)));
  return out;
}

CollisionChecker::CollisionChecker(const PairCollisionModel* model, double threshold, double margin,
                                   double table_margin)
    : model_(model), threshold_(threshold), margin_(margin), table_margin_(table_margin) {
  NERP_CHECK(threshold >= 0 && threshold <= 1,
             "CollisionChecker: threshold must be in [0, 1], got " + std::to_string(threshold));
  NERP_CHECK(margin >= 0, "CollisionChecker: margin must be >= 0, got " + std::to_string(margin));
}

void CollisionChecker::set_scene(const std::vector<Mat>& nodes, const sim::TableSpec& table,
                                 Rng& rng, const std::vector<Mat>& obstacles) {
  table_ = table;
  clouds_.clear();
  lo_.clear();
  hi_.clear();
  num_nodes_ = static_cast<int>(nodes.size());
  std::vector<Mat> clouds = nodes;
  clouds.insert(clouds.end(), obstacles.begin(), obstacles.end());
  const int cap = model_ ? model_->input_points() : 0;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    const Mat& c = clouds[i];
    NERP_CHECK_SHAPE(c.cols() == 3 && c.rows() >= 1, "CollisionChecker: cloud " +
                                                         std::to_string(i) + " is " + shape_str(c) +
                                                         ", expected (P >= 1, 3)");
    lo_.push_back(c.colwise().minCoeff().transpose());
    hi_.push_back(c.colwise().maxCoeff().transpose());
    if (cap <= 0 || c.rows() <= cap) {
      clouds_.push_back(c);
      continue;
    }
    // A random subset of `cap` rows (partial Fisher-Yates).
    std::vector<std::int32_t> order(static_cast<std::size_t>(c.rows()));
    std::iota(order.begin(), order.end(), 0);
    Mat thin(cap, 3);
    for (int k = 0; k < cap; ++k) {
      const std::size_t j =
          k + static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(c.rows() - k)));
      std::swap(order[static_cast<std::size_t>(k)], order[j]);
      thin.row(k) = c.row(order[static_cast<std::size_t>(k)]);
    }
    clouds_.push_back(std::move(thin));
  }
}

bool CollisionChecker::on_table(int node, const Vec3& shift) const {
  const auto i = static_cast<std::size_t>(node);
  const double hx = table_.half_x() - table_margin_, hy = table_.half_y() - table_margin_;
  return lo_[i].x() + shift.x() >= -hx && hi_[i].x() + shift.x() <= hx &&
         lo_[i].y() + shift.y() >= -hy && hi_[i].y() + shift.y() <= hy;
}

std::vector<std::uint8_t> CollisionChecker::collides(const std::vector<Query>& queries, Rng& rng,
                                                     CollisionStats* stats) const {
  std::vector<std::uint8_t> out(queries.size(), 0);
  if (!model_ || queries.empty()) return out;
  const int n = num_nodes(), all = static_cast<int>(clouds_.size());
  std::vector<CloudPair> pairs;
  std::vector<std::size_t> owner;  // pair -> query
  std::int64_t considered = 0;
  const float m = static_cast<float>(margin_);
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const Query& qu = queries[q];
    NERP_CHECK(qu.node >= 0 && qu.node < n && qu.offsets && qu.offsets->rows() == n,
               "CollisionChecker: bad query for node " + std::to_string(qu.node));
    const auto i = static_cast<std::size_t>(qu.node);
    const Vec3 lo_i = lo_[i] + qu.shift, hi_i = hi_[i] + qu.shift;
    for (int j = 0; j < all; ++j) {
      if (j == qu.node) continue;
      ++considered;
      const Vec3 off = j < n ? Vec3(qu.offsets->row(j).transpose()) : Vec3::Zero();
      const Vec3 lo_j = lo_[static_cast<std::size_t>(j)] + off,
                 hi_j = hi_[static_cast<std::size_t>(j)] + off;
      // Boxes apart by more than the margin along any axis: no collision possible.
      if ((lo_i.array() > hi_j.array() + m).any() || (lo_j.array() > hi_i.array() + m).any())
        continue;
      CloudPair p;
      p.moved = clouds_[i].rowwise() + qu.shift.transpose();
      p.other = clouds_[static_cast<std::size_t>(j)].rowwise() + off.transpose();
      pairs.push_back(std::move(p));
      owner.push_back(q);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<float> prob = model_->probabilities(pairs, rng);
  NERP_CHECK(prob.size() == pairs.size(), "CollisionChecker: the model returned " +
                                              std::to_string(prob.size()) + " scores for " +
                                              std::to_string(pairs.size()) + " pairs");
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (prob[k] > threshold_) out[owner[k]] = 1;
  if (stats) {
    stats->queries += static_cast<std::int64_t>(queries.size());
    stats->pairs += considered;
    stats->net_pairs += static_cast<std::int64_t>(pairs.size());
    stats->seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return out;
}

}  // namespace nerp::plan
