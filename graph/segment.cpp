#include "graph/segment.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace nerp::graph {

Vec3 Segment::centroid() const {
  NERP_CHECK(points.rows() > 0, "Segment::centroid: expected a non-empty segment");
  return points.colwise().mean().transpose();
}

Vec3 Segment::top_centroid(double band) const {
  NERP_CHECK(points.rows() > 0, "Segment::top_centroid: expected a non-empty segment");
  NERP_CHECK(band >= 0,
             "Segment::top_centroid: band " + std::to_string(band) + " m: expected >= 0");
  const float z_top = points.col(2).maxCoeff();
  Vec3 c = centroid();
  double sx = 0, sy = 0;
  Index n = 0;
  for (Index i = 0; i < points.rows(); ++i)
    if (points(i, 2) >= z_top - band) {
      sx += points(i, 0);
      sy += points(i, 1);
      ++n;
    }
  c.x() = static_cast<float>(sx / static_cast<double>(n));
  c.y() = static_cast<float>(sy / static_cast<double>(n));
  return c;
}

float Segment::footprint_radius() const {
  NERP_CHECK(points.rows() > 0, "Segment::footprint_radius: expected a non-empty segment");
  const auto xy = points.leftCols(2);
  const RowVec centre = (xy.colwise().minCoeff() + xy.colwise().maxCoeff()) / 2;
  return (xy.rowwise() - centre).rowwise().norm().maxCoeff();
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
