#pragma once
// The collision net's input for a batch of pairs: for each pair, nn::collision_input of its
// translated moved cloud and its other cloud (union, mask column, random subsample,
// NormalizeScale), optionally after rotating the pair about the table's z axis (a collision
// does not change under a rotation of both objects, so this is free augmentation).
#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "nn/pointnet2.h"
#include "train/collision_pairs.h"

namespace nerp::train {

// gap_feature: the net's (CollisionNetConfig::gap_feature), passed to nn::collision_input.
// Pair set.pairs[pairs[k]] draws its subsample (and rotation) from base.split(keys[k]), so a
// pair's input depends only on the seed path and its key, never on the batch it is in.
//   requires: pairs.size() == keys.size() >= 1, every index < set.size(); num_points >= 1.
//   ensures:  one cloud per pair, min(2P, num_points) points each, features (.., 1 + gap_feature).
nn::PointCloudBatch<float> collision_batch(const PairSet& set,
                                           const std::vector<std::size_t>& pairs,
                                           const std::vector<std::uint64_t>& keys, int num_points,
                                           const Rng& base, bool augment_yaw, bool gap_feature);

// Labels of those pairs: (n, 1), 1 = colliding.
MatT<float> collision_labels(const PairSet& set, const std::vector<std::size_t>& pairs);

}  // namespace nerp::train
