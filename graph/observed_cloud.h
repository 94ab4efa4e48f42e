#pragma once
// One observation of the scene: the camera's point cloud in the table frame (origin at the
// table centre, z up, table top at z = 0), with colours and, from the renderer, instance ids.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/tensor.h"

namespace nerp::graph {

struct ObservedCloud {
  Mat points;                     // (N, 3) xyz, metres, table frame
  Mat rgb;                        // (N, 3) colour in [0, 1]
  std::vector<std::int32_t> ids;  // (N) renderer instance ids (0 = table/background), or empty

  Index size() const { return points.rows(); }
  bool has_ids() const { return !ids.empty(); }
};

// Throws nerp::Error naming `what` (e.g. "segment_pcl: cloud") and the problem unless:
// N > 0, points and rgb are (N, 3), every value is finite, colours lie in [0, 1], and ids are
// either empty or N long. require_ids: ids must be present.
void validate(const ObservedCloud& cloud, const std::string& what, bool require_ids = false);

// The same cloud in another frame: every point p becomes to_from * p (colours and ids kept).
ObservedCloud transformed(const ObservedCloud& cloud, const Eigen::Isometry3d& to_from);
// (N, 3) points p -> to_from * p, in double before rounding back to float.
Mat transformed_points(const Mat& points, const Eigen::Isometry3d& to_from);

}  // namespace nerp::graph
