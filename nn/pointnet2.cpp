#include "nn/pointnet2.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "nn/point_sampling.h"

namespace nerp::nn {
namespace {

// Offsets must start at 0, be strictly increasing (no empty cloud) and end at `rows`.
void check_offsets(const std::vector<std::int32_t>& offsets, Index rows, const char* what) {
  NERP_CHECK_SHAPE(offsets.size() >= 2 && offsets.front() == 0,
                   std::string(what) + ": a batch needs at least one cloud");
  for (std::size_t b = 0; b + 1 < offsets.size(); ++b)
    NERP_CHECK_SHAPE(offsets[b + 1] > offsets[b],
                     std::string(what) + ": cloud " + std::to_string(b) + " is empty");
  NERP_CHECK_SHAPE(offsets.back() == rows, std::string(what) + ": offsets cover " +
                                               std::to_string(offsets.back()) + " points but " +
                                               std::to_string(rows) + " are given");
}

template <typename T>
void check_point_set(const PointSet<T>& in, int expected_features, const char* what) {
  NERP_CHECK_SHAPE(in.pos.cols() == 3,
                   std::string(what) + ": positions must be (N, 3), got " + shape_str(in.pos));
  NERP_CHECK_SHAPE(
      in.x.defined() && in.x.rows() == in.pos.rows() && in.x.cols() == expected_features,
      std::string(what) + ": features " +
          (in.x.defined() ? shape_str(in.x.value()) : std::string("(undefined)")) +
          " do not match positions " + shape_str(in.pos) + " and " +
          std::to_string(expected_features) + " feature columns");
  check_offsets(in.offsets, in.pos.rows(), what);
}

// Rows idx of m: (idx.size(), m.cols())
template <typename T>
MatT<T> take_rows(const MatT<T>& m, const std::vector<std::int32_t>& idx) {
  MatT<T> out(static_cast<Index>(idx.size()), m.cols());
  for (std::size_t k = 0; k < idx.size(); ++k) out.row(static_cast<Index>(k)) = m.row(idx[k]);
  return out;
}

}  // namespace

template <typename T>
PointCloudBatch<T> PointCloudBatch<T>::build(const std::vector<PointCloud<T>>& clouds) {
  NERP_CHECK_SHAPE(!clouds.empty(), "PointCloudBatch: a batch needs at least one cloud");
  const Index f = clouds.front().features.cols();
  Index total = 0;
  for (std::size_t b = 0; b < clouds.size(); ++b) {
    const auto& c = clouds[b];
    const std::string which = "PointCloudBatch: cloud " + std::to_string(b);
    NERP_CHECK_SHAPE(c.pos.cols() == 3,
                     which + ": positions must be (P, 3), got " + shape_str(c.pos));
    NERP_CHECK_SHAPE(c.pos.rows() >= 1, which + " is empty");
    NERP_CHECK_SHAPE(c.features.rows() == c.pos.rows() && c.features.cols() == f,
                     which + ": features " + shape_str(c.features) + " do not match positions " +
                         shape_str(c.pos) + " and " + std::to_string(f) + " feature columns");
    total += c.pos.rows();
  }
  PointCloudBatch out;
  out.pos.resize(total, 3);
  out.features.resize(total, f);
  for (const auto& c : clouds) {
    const Index o = out.offsets.back();
    out.pos.middleRows(o, c.pos.rows()) = c.pos;
    out.features.middleRows(o, c.pos.rows()) = c.features;
    out.offsets.push_back(static_cast<std::int32_t>(o + c.pos.rows()));
  }
  return out;
}

template <typename T>
void PointCloudBatch<T>::check() const {
  NERP_CHECK_SHAPE(pos.cols() == 3,
                   "PointCloudBatch: positions must be (N, 3), got " + shape_str(pos));
  NERP_CHECK_SHAPE(features.rows() == pos.rows(), "PointCloudBatch: features " +
                                                      shape_str(features) +
                                                      " do not match positions " + shape_str(pos));
  check_offsets(offsets, pos.rows(), "PointCloudBatch");
}

template <typename T>
ReluMlp<T>::ReluMlp(const std::vector<int>& sizes, Rng& rng) {
  NERP_CHECK(sizes.size() >= 2, "ReluMlp: need at least input and output sizes");
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    layers_.push_back(std::make_unique<Linear<T>>(sizes[i], sizes[i + 1], true, rng));
    this->register_module("layers." + std::to_string(i), *layers_.back());
  }
}

template <typename T>
ag::Var<T> ReluMlp<T>::forward_without_last_relu(const ag::Var<T>& x, int first) const {
  ag::Var<T> h = x;
  for (int i = first; i < num_layers(); ++i) {
    h = layer(i).forward(h);
    if (i + 1 < num_layers()) h = ag::relu(h);
  }
  return h;
}

template <typename T>
SetAbstraction<T>::SetAbstraction(double ratio, double radius, int max_neighbours,
                                  const std::vector<int>& mlp_sizes, Rng& rng)
    : ratio_(ratio), radius_(radius), max_neighbours_(max_neighbours), mlp_(mlp_sizes, rng) {
  NERP_CHECK(ratio > 0 && ratio <= 1,
             "SetAbstraction: ratio must be in (0, 1], got " + std::to_string(ratio));
  NERP_CHECK(radius > 0, "SetAbstraction: radius must be positive, got " + std::to_string(radius));
  NERP_CHECK(max_neighbours >= 1, "SetAbstraction: max_neighbours must be >= 1");
  NERP_CHECK(mlp_sizes.front() > 3,
             "SetAbstraction: the MLP input is features + 3 relative "
             "coordinates, so it must be wider than 3");
  this->register_module("mlp", mlp_);
}

template <typename T>
PointSet<T> SetAbstraction<T>::forward(const PointSet<T>& in) const {
  const Linear<T>& first = mlp_.layer(0);
  const int f = first.in_features() - 3;
  check_point_set(in, f, "SetAbstraction");

  // Sampling and grouping, cloud by cloud; indices are rows of the whole batch.
  PointSet<T> out;
  std::vector<std::int32_t> centroids;  // (M) rows of in.pos
  ag::IndexLists groups;                // centroid s -> its neighbours (rows of in.pos)
  for (std::size_t b = 0; b + 1 < in.offsets.size(); ++b) {
    const std::int32_t o = in.offsets[b], n = in.offsets[b + 1] - o;
    const auto cloud = in.pos.middleRows(o, n);
    const std::vector<std::int32_t> local = farthest_point_sampling<T>(cloud, ratio_);
    append_ball_query<T>(cloud, local, radius_, max_neighbours_, o, groups);
    for (const std::int32_t c : local) centroids.push_back(c + o);
    out.offsets.push_back(static_cast<std::int32_t>(centroids.size()));
  }
  out.pos = take_rows(in.pos, centroids);  // (M, 3)

  // The first layer on a pair is W [x_j, pos_j - pos_c] + b = (W [x_j, pos_j] + b) - W [0, pos_c]:
  // computed once per point and once per centroid, then gathered, instead of a GEMM over every
  // (centroid, neighbour) pair (~1/3 of SA2's work at the paper's widths). Same function.
  const ag::Var<T> per_point =
      first.forward(ag::concat_cols<T>({in.x, ag::Var<T>(in.pos)}));  // (N, h0)
  MatT<T> centroid_input = MatT<T>::Zero(out.pos.rows(), f + 3);      // (M, F + 3)
  centroid_input.rightCols(3) = out.pos;
  const ag::Var<T> per_centroid =
      ag::linear(ag::Var<T>(std::move(centroid_input)), first.weight);  // (M, h0)

  // Without gradients (the planner), centroids go in blocks of ~kChunkPairs pairs so the pair
  // tensors stay in cache; with gradients one block, since every gather's backward scatters
  // into a buffer the size of its source. Same values either way.
  const std::int32_t m = groups.num_lists();
  if (ag::grad_enabled()) {
    out.x = pool(per_point, per_centroid, groups, 0, m);
    return out;
  }
  std::vector<ag::Var<T>> blocks;
  for (std::int32_t s0 = 0; s0 < m;) {
    std::int32_t s1 = s0 + 1;
    while (s1 < m && groups.offsets[s1 + 1] - groups.offsets[s0] <= kChunkPairs) ++s1;
    blocks.push_back(pool(per_point, per_centroid, groups, s0, s1));
    s0 = s1;
  }
  out.x = blocks.size() == 1 ? blocks.front() : ag::concat_rows(blocks);
  return out;
}

template <typename T>
ag::Var<T> SetAbstraction<T>::pool(const ag::Var<T>& per_point, const ag::Var<T>& per_centroid,
                                   const ag::IndexLists& groups, std::int32_t s0,
                                   std::int32_t s1) const {
  const std::int32_t p0 = groups.offsets[s0], p1 = groups.offsets[s1];
  const std::vector<std::int32_t> neighbour(groups.items.begin() + p0,
                                            groups.items.begin() + p1);   // pair -> its point
  std::vector<std::int32_t> centroid(static_cast<std::size_t>(p1 - p0));  // pair -> its centroid
  // Pairs are stored centroid after centroid: centroid s pools a contiguous range of pair rows.
  ag::IndexLists pairs_of;
  pairs_of.offsets.resize(static_cast<std::size_t>(s1 - s0) + 1);
  for (std::int32_t s = s0; s < s1; ++s) {
    std::fill(centroid.begin() + (groups.offsets[s] - p0),
              centroid.begin() + (groups.offsets[s + 1] - p0), s);
    pairs_of.offsets[static_cast<std::size_t>(s - s0) + 1] = groups.offsets[s + 1] - p0;
  }
  pairs_of.items.resize(centroid.size());
  std::iota(pairs_of.items.begin(), pairs_of.items.end(), 0);
  ag::Var<T> h = ag::sub(ag::gather_rows(per_point, neighbour),
                         ag::gather_rows(per_centroid, centroid));  // (pairs, h0)
  if (mlp_.num_layers() > 1) h = mlp_.forward_without_last_relu(ag::relu(h), 1);
  return ag::relu(ag::segment_max(h, pairs_of));  // (s1 - s0, out)
}

template <typename T>
GlobalSetAbstraction<T>::GlobalSetAbstraction(const std::vector<int>& mlp_sizes, Rng& rng)
    : mlp_(mlp_sizes, rng) {
  NERP_CHECK(mlp_sizes.front() > 3,
             "GlobalSetAbstraction: the MLP input is features + 3 "
             "coordinates, so it must be wider than 3");
  this->register_module("mlp", mlp_);
}

template <typename T>
ag::Var<T> GlobalSetAbstraction<T>::forward(const PointSet<T>& in) const {
  check_point_set(in, mlp_.layer(0).in_features() - 3, "GlobalSetAbstraction");
  ag::IndexLists clouds;  // cloud b -> its rows
  clouds.offsets = in.offsets;
  clouds.items.resize(static_cast<std::size_t>(in.offsets.back()));
  std::iota(clouds.items.begin(), clouds.items.end(), 0);
  const ag::Var<T> z =
      mlp_.forward_without_last_relu(ag::concat_cols<T>({in.x, ag::Var<T>(in.pos)}));  // (N, out)
  return ag::relu(ag::segment_max(z, clouds));                                         // (B, out)
}

template struct PointCloudBatch<float>;
template struct PointCloudBatch<double>;
template class ReluMlp<float>;
template class ReluMlp<double>;
template class SetAbstraction<float>;
template class SetAbstraction<double>;
template class GlobalSetAbstraction<float>;
template class GlobalSetAbstraction<double>;

}  // namespace nerp::nn
