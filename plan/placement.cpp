#include "plan/placement.h"

#include <algorithm>
#include <numeric>
#include <vector>

#include "core/error.h"

namespace nerp::plan {

PlacementMap placement_map(const Vec3& p_best, const Mat& candidates, int k, double radius) {
  NERP_CHECK_SHAPE(candidates.cols() == 3 || candidates.rows() == 0,
                   "placement_map: candidates " + shape_str(candidates) + ", expected (N, 3)");
  NERP_CHECK(k >= 1 && radius >= 0, "placement_map: expected k >= 1 and radius >= 0");
  std::vector<float> dist(static_cast<std::size_t>(candidates.rows()));
  std::vector<Index> inside;
  for (Index i = 0; i < candidates.rows(); ++i) {
    dist[static_cast<std::size_t>(i)] = (candidates.row(i).transpose() - p_best).norm();
    if (dist[static_cast<std::size_t>(i)] <= radius) inside.push_back(i);
  }
  std::stable_sort(inside.begin(), inside.end(), [&](Index a, Index b) {
    return dist[static_cast<std::size_t>(a)] < dist[static_cast<std::size_t>(b)];
  });
  if (static_cast<int>(inside.size()) > k) inside.resize(static_cast<std::size_t>(k));
  PlacementMap out;
  out.points.resize(static_cast<Index>(inside.size()), 3);
  out.cost.resize(static_cast<Index>(inside.size()));
  for (std::size_t m = 0; m < inside.size(); ++m) {
    out.points.row(static_cast<Index>(m)) = candidates.row(inside[m]);
    out.cost(static_cast<Index>(m)) = dist[static_cast<std::size_t>(inside[m])];
  }
  return out;
}

}  // namespace nerp::plan
