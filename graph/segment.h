#pragma once
// One segmented object of an observation: which points of the cloud it owns, and its cloud.
#include <cstdint>
#include <vector>

#include "core/tensor.h"
#include "graph/observed_cloud.h"

namespace nerp::graph {

struct Segment {
  std::vector<std::int32_t> indices;  // (n) rows of the observed cloud, ascending
  Mat points;                         // (n, 3) those rows' xyz, table frame
  Mat rgb;                            // (n, 3) those rows' colours in [0, 1]
  std::int32_t instance_id = -1;      // oracle: the renderer's id; pcl: -1 (unknown)

  Index size() const { return points.rows(); }
  Vec3 centroid() const;  // requires: size() > 0
  // x, y: the mean of the points within `band` metres of the highest one; z: centroid().z. The
  // top of an object is seen from every camera above the table, so this moves far less with the
  // viewpoint than the centroid of a partial view does (whose visible sides change as the object
  // moves across the image). requires: size() > 0, band >= 0.
  Vec3 top_centroid(double band) const;
  // The radius of the circle about the centre of the points' x, y bounding box that holds every
  // point's x, y: the object's footprint as this view shows it (a view that sees the top of a
  // box or a mug sees all of its footprint). requires: size() > 0.
  float footprint_radius() const;
};

// Gathers the rows `indices` of `cloud` into a Segment.
//   requires: every index in [0, cloud.size()); throws nerp::Error otherwise.
Segment make_segment(const ObservedCloud& cloud, std::vector<std::int32_t> indices,
                     std::int32_t instance_id = -1);

}  // namespace nerp::graph
