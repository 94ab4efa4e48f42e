#include "graph/segment.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace nerp::graph {

Vec3 Segment::centroid() const {
  NERP_CHECK(points.rows() > 0, "Segment::centroid: expected a non-empty segment");
  return points.colwise().mean().transpose();
}

Segment make_segment(const ObservedCloud& cloud, std::vector<std::int32_t> indices,
                     std::int32_t instance_id) {
  std::sort(indices.begin(), indices.end());
  Segment s;
  s.instance_id = instance_id;
  s.points.resize(static_cast<Index>(indices.size()), 3);
  s.rgb.resize(static_cast<Index>(indices.size()), 3);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::int32_t i = indices[k];
    NERP_CHECK(i >= 0 && i < cloud.size(), "make_segment: indices: " + std::to_string(i) +
                                               " is outside the cloud's " +
                                               std::to_string(cloud.size()) + " points");
    s.points.row(static_cast<Index>(k)) = cloud.points.row(i);
    s.rgb.row(static_cast<Index>(k)) = cloud.rgb.row(i);
  }
  s.indices = std::move(indices);
  return s;
}

}  // namespace nerp::graph
