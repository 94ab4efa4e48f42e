#pragma once
// PointNet++ layers (Qi et al. 2017) as in PyTorch Geometric's PointNet++ example: set
// abstraction (farthest point sampling, ball query, a PointNet on every neighbourhood, max) and
// global set abstraction (a PointNet on every point, max over each cloud). Batches hold many
// clouds of different sizes; sampling and grouping never cross a cloud's boundary, so a batch
// computes exactly what its clouds would one by one, in a few large GEMMs.
//
// Differences from the PyG example, on purpose:
// - The MLPs are Linear -> ReLU per layer, without the example's BatchNorm (the paper does not
//   list one, and batch statistics would couple a planner's batch of proposals).
// - PyG's PointNetConv adds "self loops" by default; in the bipartite points -> centroids case
//   that links point i to centroid i by their row numbers, which is not a geometric relation.
//   We keep the ball query's neighbourhood as it is (a centroid is its own neighbour anyway).
#include <cstdint>
#include <memory>
#include <vector>

#include "autograd/ops.h"
#include "nn/linear.h"

namespace nerp::nn {

// One cloud: positions and per-point input features.
template <typename T>
struct PointCloud {
  MatT<T> pos;       // (P, 3)
  MatT<T> features;  // (P, F)
};

// Clouds concatenated row-wise; cloud b owns rows [offsets[b], offsets[b+1]).
template <typename T>
struct PointCloudBatch {
  MatT<T> pos;                           // (N, 3)
  MatT<T> features;                      // (N, F)
  std::vector<std::int32_t> offsets{0};  // num_clouds() + 1 entries

  std::int32_t num_clouds() const { return static_cast<std::int32_t>(offsets.size()) - 1; }
  std::int32_t num_points() const { return offsets.back(); }
  std::int32_t cloud_size(std::int32_t b) const { return offsets[b + 1] - offsets[b]; }

  // requires: at least one cloud; every cloud non-empty, pos (P, 3), features (P, F) with the
  //           same F for all. Throws nerp::ShapeError naming the cloud.
  static PointCloudBatch build(const std::vector<PointCloud<T>>& clouds);
  // Throws nerp::ShapeError if the shapes and offsets are inconsistent or a cloud is empty.
  void check() const;
};

// The points of every cloud of a batch at one level of the hierarchy, with their features.
template <typename T>
struct PointSet {
  ag::Var<T> x;                          // (N, F) features
  MatT<T> pos;                           // (N, 3) positions (constants: no gradient)
  std::vector<std::int32_t> offsets{0};  // cloud b owns rows [offsets[b], offsets[b+1])
};

// Linear -> ReLU for every layer (PyG example's MLP without BatchNorm). Parameters are named
// "layers.<i>.weight/bias" like nn::Mlp's.
template <typename T>
class ReluMlp : public Module<T> {
 public:
  // sizes {in, hidden..., out}, at least 2 entries.
  ReluMlp(const std::vector<int>& sizes, Rng& rng);
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const Linear<T>& layer(int i) const { return *layers_[static_cast<std::size_t>(i)]; }
  // Layers first..last applied to x (N, in of layer `first`) -> (N, out), with every ReLU but
  // the last: callers max-pool first and apply the last ReLU to the pooled rows, since
  // max(ReLU(z)) = ReLU(max(z)) (same values and, ties aside, the same gradient).
  ag::Var<T> forward_without_last_relu(const ag::Var<T>& x, int first = 0) const;

 private:
  std::vector<std::unique_ptr<Linear<T>>> layers_;
};

// Set abstraction: centroids by farthest point sampling (ratio), neighbourhoods by ball query
// (radius, at most max_neighbours), h_c = max_{j in N(c)} MLP([x_j, pos_j - pos_c]).
template <typename T>
class SetAbstraction : public Module<T> {
 public:
  // mlp_sizes {F + 3, hidden..., out}: the input is a neighbour's feature and relative position.
  SetAbstraction(double ratio, double radius, int max_neighbours, const std::vector<int>& mlp_sizes,
                 Rng& rng);
  // requires: in.x (N, F) with N == in.pos.rows(), every cloud non-empty.
  // ensures:  out.x (M, out), out.pos (M, 3) the centroids, cloud b keeping
  //           fps_sample_count(size_b, ratio) of its points. Throws nerp::ShapeError.
  PointSet<T> forward(const PointSet<T>& in) const;

 private:
  static constexpr std::int32_t kChunkPairs = 8192;
  // relu(max over each centroid's pairs of the MLP) for centroids [s0, s1).
  // per_point (N, h0), per_centroid (M, h0) -> (s1 - s0, out)
  ag::Var<T> pool(const ag::Var<T>& per_point, const ag::Var<T>& per_centroid,
                  const ag::IndexLists& groups, std::int32_t s0, std::int32_t s1) const;

  double ratio_, radius_;
  int max_neighbours_;
  ReluMlp<T> mlp_;
};

// Global set abstraction: h_b = max_{i in cloud b} MLP([x_i, pos_i]).
template <typename T>
class GlobalSetAbstraction : public Module<T> {
 public:
  // mlp_sizes {F + 3, hidden..., out}
  GlobalSetAbstraction(const std::vector<int>& mlp_sizes, Rng& rng);
  // requires: in.x (N, F), every cloud non-empty. ensures: (num clouds, out).
  ag::Var<T> forward(const PointSet<T>& in) const;

 private:
  ReluMlp<T> mlp_;
};

}  // namespace nerp::nn
