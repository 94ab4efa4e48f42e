#pragma once
// The collision network u_ξ (paper IV-E, docs/design.md §6.6): PointNet++ on a sample of the
// union of two object clouds, each point carrying a mask feature (0: the moved object, 1: the
// other).
//
//   SA(0.5, 0.4, MLP[1+3, 32, 32, 64]) -> SA(0.25, 0.6, MLP[64+3, 128, 128])
//   -> GlobalSA(MLP[128+3, 256, 512]) -> FC(512,256)-ReLU-FC(256,128)-ReLU-FC(128,1)
//
// The output is a logit; the caller applies the sigmoid (or trains with BCE-with-logits), as
// for the other heads. Parameter names: "sa1.mlp.layers.0.weight", ..., "sa2...",
// "global_sa.mlp.layers.<i>...", "head.layers.<i>...".
#include <vector>

#include "nn/mlp.h"
#include "nn/pointnet2.h"

namespace nerp::nn {

struct CollisionNetConfig {
  int in_features = 1;  // the mask column, + 1 with gap_feature
  // A second feature column per point: its distance to the nearest point of the other object's
  // whole observed cloud (docs/design.md §6.6). Off in the paper's net (models/default/collision).
  bool gap_feature = false;
  int max_neighbours = 64;
  double sa1_ratio = 0.5, sa1_radius = 0.4;
  std::vector<int> sa1_hidden = {32, 32, 64};
  double sa2_ratio = 0.25, sa2_radius = 0.6;
  std::vector<int> sa2_hidden = {128, 128};
  std::vector<int> global_hidden = {256, 512};
  std::vector<int> head_hidden = {256, 128};  // then FC(.., 1)
};

template <typename T>
class CollisionNet : public Module<T> {
 public:
  // requires: every hidden list non-empty, sizes positive. Throws nerp::Error.
  CollisionNet(const CollisionNetConfig& config, Rng& init_rng);
  // requires: batch.features (N, config.in_features), batch.check() passes.
  // ensures:  (num_clouds, 1) collision logits. Throws nerp::ShapeError on a bad batch.
  ag::Var<T> forward(const PointCloudBatch<T>& batch) const;
  const CollisionNetConfig& config() const { return config_; }

 private:
  CollisionNetConfig config_;
  SetAbstraction<T> sa1_, sa2_;
  GlobalSetAbstraction<T> global_sa_;
  Mlp<T> head_;
};

// The gap feature's scale (metres): a point's distance to the other cloud enters as
// min(d, kGapRange) / kGapRange, so contact-scale gaps (0-1 cm) span a fifth of [0, 1] and
// everything from 5 cm on reads as "far" — after NormalizeScale the positions lose the metric
// scale that decides contact, and this column keeps it.
inline constexpr double kGapRange = 0.05;
// The clouds' density the gap column is measured at: the datasets' points_per_object (256,
// configs/datagen.yaml), the clouds the pairs are made of. A sparser cloud reads larger gaps, so
// the trainer refuses other datasets for a gap net and the planner thins clouds to this.
inline constexpr int kGapCloudPoints = 256;

// The network input for "does `moved` collide with `other`": the union of both clouds with the
// mask column (0 for moved, 1 for other), a random subsample of `num_points` of its points
// without replacement (all points, shuffled, if there are fewer), then PyG's NormalizeScale.
// The shuffle matters: farthest point sampling starts at the first point, and ball query keeps
// the first neighbours in row order, so a fixed order would bias both towards one object.
// With gap_feature each kept point also carries min(d, kGapRange) / kGapRange, d its distance
// (metres, before normalisation) to the nearest point of the other object's whole cloud; the
// random draws are the same with and without it.
//   requires: moved (P0, 3), other (P1, 3), P0, P1 >= 1, finite; num_points >= 1.
//             Throws nerp::ShapeError / nerp::Error.
//   ensures:  pos (min(P0 + P1, num_points), 3) normalised, features (same rows, 1 + gap_feature).
template <typename T>
PointCloud<T> collision_input(const MatT<T>& moved, const MatT<T>& other, int num_points, Rng& rng,
                              bool gap_feature = false);

}  // namespace nerp::nn
