#include "nn/collision_net.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "nn/point_sampling.h"

namespace nerp::nn {
namespace {

// {in, hidden...}
std::vector<int> with_input(int in, const std::vector<int>& hidden, const char* what) {
  NERP_CHECK(!hidden.empty(), std::string("CollisionNet: ") + what + " has no layers");
  std::vector<int> sizes{in};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  return sizes;
}

// FC(.., hidden...)-ReLU-...-FC(.., 1): logits, no dropout (the paper lists none).
MlpSpec head_spec(const CollisionNetConfig& c) {
  MlpSpec spec;
  spec.sizes = with_input(c.global_hidden.back(), c.head_hidden, "head");
  spec.sizes.push_back(1);
  return spec;
}

}  // namespace

template <typename T>
CollisionNet<T>::CollisionNet(const CollisionNetConfig& c, Rng& rng)
    : config_(c),
      sa1_(c.sa1_ratio, c.sa1_radius, c.max_neighbours,
           with_input(c.in_features + 3, c.sa1_hidden, "sa1"), rng),
      sa2_(c.sa2_ratio, c.sa2_radius, c.max_neighbours,
           with_input(c.sa1_hidden.back() + 3, c.sa2_hidden, "sa2"), rng),
      global_sa_(with_input(c.sa2_hidden.back() + 3, c.global_hidden, "global_sa"), rng),
      head_(head_spec(c), rng) {
  this->register_module("sa1", sa1_);
  this->register_module("sa2", sa2_);
  this->register_module("global_sa", global_sa_);
  this->register_module("head", head_);
}

template <typename T>
ag::Var<T> CollisionNet<T>::forward(const PointCloudBatch<T>& batch) const {
  batch.check();
  NERP_CHECK_SHAPE(batch.features.cols() == config_.in_features,
                   "CollisionNet: features " + shape_str(batch.features) + " but the net takes " +
                       std::to_string(config_.in_features) + " feature column(s)");
  PointSet<T> level{ag::Var<T>(batch.features), batch.pos, batch.offsets};
  level = sa1_.forward(level);
  level = sa2_.forward(level);
  return head_.forward(global_sa_.forward(level));  // (B, 1)
}

namespace {

// min(distance from (x, y, z) to the nearest row of cloud (P, 3), kGapRange) / kGapRange.
template <typename T>
T scaled_gap(T x, T y, T z, const MatT<T>& cloud) {
  const T far = static_cast<T>(kGapRange);
  T best = far * far;
  for (Index j = 0; j < cloud.rows(); ++j) {
    const T dx = cloud(j, 0) - x, dy = cloud(j, 1) - y, dz = cloud(j, 2) - z;
    best = std::min(best, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(best) / far;
}

}  // namespace

template <typename T>
PointCloud<T> collision_input(const MatT<T>& moved, const MatT<T>& other, int num_points, Rng& rng,
                              bool gap_feature) {
  NERP_CHECK_SHAPE(
      moved.cols() == 3 && moved.rows() >= 1,
      "collision_input: the moved cloud must be (P0 >= 1, 3), got " + shape_str(moved));
  NERP_CHECK_SHAPE(
      other.cols() == 3 && other.rows() >= 1,
      "collision_input: the other cloud must be (P1 >= 1, 3), got " + shape_str(other));
  NERP_CHECK(num_points >= 1,
             "collision_input: num_points must be >= 1, got " + std::to_string(num_points));
  const Index total = moved.rows() + other.rows();
  const Index keep = std::min<Index>(total, num_points);
  // A partial Fisher-Yates shuffle: the first `keep` entries are a uniform random sample in
  // random order.
  std::vector<std::int32_t> order(static_cast<std::size_t>(total));
  std::iota(order.begin(), order.end(), 0);
  for (Index i = 0; i < keep; ++i) {
    const Index j = i + static_cast<Index>(rng.below(static_cast<std::uint64_t>(total - i)));
    std::swap(order[i], order[j]);
  }
  PointCloud<T> out;
  MatT<T> pos(keep, 3);  // (keep, 3) before normalisation
  out.features.resize(keep, gap_feature ? 2 : 1);
  for (Index k = 0; k < keep; ++k) {
    const Index i = order[k];
    const bool is_moved = i < moved.rows();
    pos.row(k) = is_moved ? moved.row(i) : other.row(i - moved.rows());
    out.features(k, 0) = is_moved ? T(0) : T(1);
    if (gap_feature)
      out.features(k, 1) = scaled_gap<T>(pos(k, 0), pos(k, 1), pos(k, 2), is_moved ? other : moved);
  }
  out.pos = normalize_scale<T>(pos);
  return out;
}

template class CollisionNet<float>;
template class CollisionNet<double>;
template PointCloud<float> collision_input<float>(const MatT<float>&, const MatT<float>&, int, Rng&,
                                                  bool);
template PointCloud<double> collision_input<double>(const MatT<double>&, const MatT<double>&, int,
                                                    Rng&, bool);

}  // namespace nerp::nn
