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

template <typename T>
T squared_distance(const T* a, const T* b) {
  const T dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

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
  // dist[i]: squared distance of point i to the chosen set, updated once per pick.
  std::vector<T> dist(static_cast<std::size_t>(n), std::numeric_limits<T>::infinity());
  const T* p = pos.data();
  const Index stride = pos.outerStride();
  std::int32_t last = 0;
  chosen.push_back(last);
  for (std::int32_t pick = 1; pick < k; ++pick) {
    const T* c = p + last * stride;
    T best = -1;  // below every distance, so the first maximum wins (torch.argmax)
    std::int32_t arg = 0;
    for (std::int32_t i = 0; i < n; ++i) {
      const T d = std::min(dist[i], squared_distance(p + i * stride, c));
      dist[i] = d;
      if (d > best) {
        best = d;
        arg = i;
      }
    }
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
  const T* p = pos.data();
  const Index stride = pos.outerStride();
  out.items.reserve(out.items.size() + centroids.size() * static_cast<std::size_t>(max_neighbours));
  out.offsets.reserve(out.offsets.size() + centroids.size());
  for (const std::int32_t c : centroids) {
    NERP_CHECK(c >= 0 && c < n, "ball query: centroid index " + std::to_string(c) +
                                    " out of range for " + std::to_string(n) + " points");
    const T* pc = p + c * stride;
    int found = 0;
    for (std::int32_t i = 0; i < n && found < max_neighbours; ++i) {
      if (squared_distance(p + i * stride, pc) < r2) {
        out.items.push_back(i + item_offset);
        ++found;
      }
    }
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
