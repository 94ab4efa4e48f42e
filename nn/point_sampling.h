#pragma once
// Index computations of PointNet++ (no gradients flow through them): farthest point sampling,
// ball query, and the NormalizeScale transform of PyTorch Geometric. They follow torch_cluster's
// and PyG's definitions so that the paper's ratios and radii mean what they meant there.
#include <cstdint>
#include <vector>

#include "autograd/index_lists.h"
#include "core/tensor.h"

namespace nerp::nn {

// A read-only view of a (P, 3) block of points (a whole matrix, or one cloud's rows of a batch).
template <typename T>
using PointsRef = Eigen::Ref<const MatT<T>>;

// Number of points farthest point sampling keeps: ceil(ratio * P), computed in float as
// torch_cluster does (deg.float() * ratio).ceil().
//   requires: num_points >= 1, 0 < ratio <= 1
std::int32_t fps_sample_count(std::int32_t num_points, double ratio);

// Farthest point sampling, torch_cluster.fps(random_start=False): start at point 0, then
// repeatedly take the point whose squared distance to the chosen set is largest (ties: the
// lowest index, as torch.argmax).
//   requires: pos (P, 3) with P >= 1; 0 < ratio <= 1. Throws nerp::ShapeError / nerp::Error.
//   ensures:  returns fps_sample_count(P, ratio) row indices into pos; the first is 0; they are
//             distinct unless pos has fewer distinct points than that (then 0 repeats, as in
//             torch_cluster).
template <typename T>
std::vector<std::int32_t> farthest_point_sampling(const PointsRef<T>& pos, double ratio);

// Ball query, torch_cluster.radius: for every centroid, the points p with
// ||p - centroid||^2 < r^2, the first `max_neighbours` of them in index order (the CUDA
// kernel's order; its CPU KD-tree returns them in tree order instead).
//   requires: pos (P, 3); every centroid in [0, P); r > 0; max_neighbours >= 1.
//   ensures:  list s holds the neighbours of centroids[s] as row indices into pos, ascending;
//             it is never empty (a centroid is its own neighbour).
template <typename T>
ag::IndexLists ball_query(const PointsRef<T>& pos, const std::vector<std::int32_t>& centroids,
                          double r, int max_neighbours);

// ball_query appending its lists to `out` with every item shifted by `item_offset` (batching:
// pos is one cloud of a batch whose first row is item_offset). Same requirements.
template <typename T>
void append_ball_query(const PointsRef<T>& pos, const std::vector<std::int32_t>& centroids,
                       double r, int max_neighbours, std::int32_t item_offset, ag::IndexLists& out);

// PyG's NormalizeScale: centre at the mean, then scale by 0.999999 / max |coordinate|, so the
// cloud lies inside the open cube (-1, 1)^3. (PyG scales by the largest *coordinate*, not the
// largest distance from the centre; we do the same so the paper's radii keep their meaning.)
// A cloud whose points all coincide is only centred (PyG would divide by zero).
//   requires: pos (P, 3) with P >= 1. Throws nerp::ShapeError.
//   ensures:  returns (P, 3).
template <typename T>
MatT<T> normalize_scale(const PointsRef<T>& pos);

}  // namespace nerp::nn
