#include "train/collision_batch.h"

#include <cmath>

#include "core/error.h"
#include "nn/collision_net.h"

namespace nerp::train {

nn::PointCloudBatch<float> collision_batch(const PairSet& set,
                                           const std::vector<std::size_t>& pairs,
                                           const std::vector<std::uint64_t>& keys, int num_points,
                                           const Rng& base, bool augment_yaw, bool gap_feature) {
  NERP_CHECK(!pairs.empty() && pairs.size() == keys.size(),
             "collision_batch: " + std::to_string(pairs.size()) + " pairs and " +
                 std::to_string(keys.size()) + " keys");
  std::vector<nn::PointCloud<float>> clouds;
  clouds.reserve(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    NERP_CHECK(pairs[k] < set.size(), "collision_batch: pair " + std::to_string(pairs[k]) + " of " +
                                          std::to_string(set.size()));
    const CollisionPair& p = set.pairs[pairs[k]];
    Rng rng = base.split(keys[k]);
    MatT<float> moved = set.moved_cloud(p);  // (P, 3)
    MatT<float> other = set.cloud(p.other);  // (P, 3)
    if (augment_yaw) {
      const double a = rng.uniform(0, 2 * 3.14159265358979323846);
      Eigen::Matrix3f r = Eigen::Matrix3f::Identity();
      r.topLeftCorner<2, 2>() << static_cast<float>(std::cos(a)), static_cast<float>(-std::sin(a)),
          static_cast<float>(std::sin(a)), static_cast<float>(std::cos(a));
      moved = moved * r.transpose();  // rows are points: p' = R p
      other = other * r.transpose();
    }
    clouds.push_back(nn::collision_input<float>(moved, other, num_points, rng, gap_feature));
  }
  return nn::PointCloudBatch<float>::build(clouds);
}

MatT<float> collision_labels(const PairSet& set, const std::vector<std::size_t>& pairs) {
  MatT<float> y(static_cast<Index>(pairs.size()), 1);
  for (std::size_t k = 0; k < pairs.size(); ++k)
    y(static_cast<Index>(k), 0) = set.pairs.at(pairs[k]).collides ? 1.0f : 0.0f;
  return y;
}

}  // namespace nerp::train
