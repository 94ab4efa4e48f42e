#include "nn/point_sampling.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace nerp::nn {
namespace {

template <typename T>
void check_points(const PointsRef<T>& pos, const char* what) {
  NERP_CHECK_SHAPE(pos.cols() == 3, std::string(what) + ": points must be (P, 3), got " +
                                        shape_str(pos.rows(), pos.cols()));
  NERP_CHECK_SHAPE(pos.rows() >= 1,
                   std::string(what) + ": empty point cloud " + shape_str(pos.rows(), pos.cols()));
  NERP_CHECK(pos.allFinite(), std::string(what) + ": point cloud has non-finite coordinates");
}

// A cloud as three coordinate columns, so distance passes over all points vectorise.
template <typename T>
struct Columns {
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  Array x, y, z;
  explicit Columns(const PointsRef<T>& pos) : x(pos.col(0)), y(pos.col(1)), z(pos.col(2)) {}
  // out(i) = ||p_i - p_c||^2, summed in the order (dx^2 + dy^2) + dz^2.
  void squared_distances(std::int32_t c, Array& out) const {
    out = (x - x(c)).square() + (y - y(c)).square() + (z - z(c)).square();
  }
};

}  // namespace

std::int32_t fps_sample_count(std::int32_t num_points, double ratio) {
  NERP_CHECK(num_points >= 1, "farthest point sampling: no points");
  NERP_CHECK(ratio > 0 && ratio <= 1,
             "farthest point sampling: ratio must be in (0, 1], got " + std::to_string(ratio));
  const float k = std::ceil(static_cast<float>(num_points) * static_cast<float>(ratio));
  return std::min(num_points, std::max<std::int32_t>(1, static_cast<std::int32_t>(k)));
}

template <typename T>
std::vector<std::int32_t> farthest_point_sampling(const PointsRef<T>& pos, double ratio) {
  check_points<T>(pos, "farthest point sampling");
  const auto n = static_cast<std::int32_t>(pos.rows());
  const std::int32_t k = fps_sample_count(n, ratio);
  std::vector<std::int32_t> chosen;
  chosen.reserve(static_cast<std::size_t>(k));
  const Columns<T> cols(pos);
  // dist(i): squared distance of point i to the chosen set; d: to the latest pick.
  typename Columns<T>::Array dist(n), d(n);
  dist.setConstant(std::numeric_limits<T>::infinity());
  std::int32_t last = 0;
  chosen.push_back(last);
  for (std::int32_t pick = 1; pick < k; ++pick) {
    cols.squared_distances(last, d);
    dist = dist.min(d);
    // The first index holding the maximum (torch.argmax): a vectorised max, then a scan.
    const T best = dist.maxCoeff();
    std::int32_t arg = 0;
    while (dist(arg) != best) ++arg;
    last = arg;
    chosen.push_back(last);
  }
  return chosen;
}

template <typename T>
void append_ball_query(const PointsRef<T>& pos, const std::vector<std::int32_t>& centroids,
                       double r, int max_neighbours, std::int32_t item_offset,
                       ag::IndexLists& out) {
  check_points<T>(pos, "ball query");
  NERP_CHECK(r > 0, "ball query: radius must be positive, got " + std::to_string(r));
  NERP_CHECK(max_neighbours >= 1,
             "ball query: max_neighbours must be >= 1, got " + std::to_string(max_neighbours));
  const auto n = static_cast<std::int32_t>(pos.rows());
  const T r2 = static_cast<T>(r * r);
  const Columns<T> cols(pos);
  typename Columns<T>::Array d(n);
  std::vector<std::int32_t> hits(static_cast<std::size_t>(n) + 1);  // one spare slot, see below
  out.items.reserve(out.items.size() + centroids.size() * static_cast<std::size_t>(max_neighbours));
  out.offsets.reserve(out.offsets.size() + centroids.size());
  for (const std::int32_t c : centroids) {
    NERP_CHECK(c >= 0 && c < n, "ball query: centroid index " + std::to_string(c) +
                                    " out of range for " + std::to_string(n) + " points");
    cols.squared_distances(c, d);
    // Branch-free collection: always write the candidate, advance only on a hit (the write
    // past the last hit lands in the spare slot).
    int found = 0;
    for (std::int32_t i = 0; i < n && found < max_neighbours; ++i) {
      hits[static_cast<std::size_t>(found)] = i;
      found += d(i) < r2 ? 1 : 0;
    }
    for (int k = 0; k < found; ++k)
      out.items.push_back(hits[static_cast<std::size_t>(k)] + item_offset);
    out.offsets.push_back(static_cast<std::int32_t>(out.items.size()));
  }
}

template <typename T>
ag::IndexLists ball_query(const PointsRef<T>& pos, const std::vector<std::int32_t>& centroids,
                          double r, int max_neighbours) {
  ag::IndexLists lists;
  append_ball_query<T>(pos, centroids, r, max_neighbours, 0, lists);
  return lists;
}

template <typename T>
MatT<T> normalize_scale(const PointsRef<T>& pos) {
  check_points<T>(pos, "normalize_scale");
  MatT<T> out = pos.rowwise() - pos.colwise().mean();
  const T extent = out.cwiseAbs().maxCoeff();
  if (extent > 0) out *= (T(1) / extent) * static_cast<T>(0.999999);  // PyG's order of operations
  return out;
}

#define NERP_INSTANTIATE(T)                                                                    \
  template std::vector<std::int32_t> farthest_point_sampling<T>(const PointsRef<T>&, double);  \
  template ag::IndexLists ball_query<T>(const PointsRef<T>&, const std::vector<std::int32_t>&, \
                                        double, int);                                          \
  template void append_ball_query<T>(const PointsRef<T>&, const std::vector<std::int32_t>&,    \
                                     double, int, std::int32_t, ag::IndexLists&);              \
  template MatT<T> normalize_scale<T>(const PointsRef<T>&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::nn
