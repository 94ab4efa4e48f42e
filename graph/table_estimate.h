#pragma once
// The table perceived from a camera frame, not given (docs/design.md §15): a robot has no true
// table extents. From the frame's cloud alone:
//
//   1. the dominant plane: RANSAC (PCL, graph/pcl_clustering.h), restricted to planes whose
//      normal is within max_tilt_deg of `up` when an up direction is known (T_base_camera);
//   2. its inliers: every point within plane_distance of it;
//   3. the table's rectangle: oriented as the minimum-area rectangle (OpenCV's minAreaRect) of
//      the inliers projected on the plane, its sides where the inliers' density along each
//      axis ends (1 mm bins; robust to the few noisy points thrown out at grazing edges);
//   4. a table frame like the simulator's: z along the plane normal, pointing to the camera's
//      side (or along `up`), origin on the plane at the rectangle's centre, y = z x x, and x
//      along the side nearest to the base's x axis, pointing its way, when that is known (a
//      robot's base; the simulator's table), else along the longer side. minAreaRect's angle
//      alone would leave which side and which way arbitrary.
//
// The rectangle is what the camera saw of the table: a table that leaves the image is
// under-estimated by what is outside it. Objects standing on it are seen there too, so
// cover_resting grows the rectangle under them (step 5, once the objects are segmented).
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/config.h"
#include "core/tensor.h"
#include "graph/segment.h"

namespace nerp::graph {

struct TableEstimateParams {
  double plane_distance = 0.006;  // RANSAC / inlier distance, metres (a 1 mm + 2 mm/m^2 camera
                                  // at 1.2 m has ~4 mm of noise)
  int plane_iterations = 500;
  double max_tilt_deg = 30;  // allowed angle between the normal and `up`, when up is given
  int min_inliers = 500;     // fewer: no table found (an error)
  // Step 5 (cover_resting): the table reaches at least cover_margin beyond every segment whose
  // lowest point is within rest_height of the plane (an object standing on it). false: the
  // rectangle of the plane's inliers alone.
  bool cover_objects = true;
  double cover_margin = 0.01;  // metres (datagen keeps objects 1 cm from the edge)
  double rest_height = 0.02;   // metres above the plane

  // Throws nerp::Error naming the field and value when one is out of range.
  void validate() const;
  // Keys: plane_distance, plane_iterations, max_tilt_deg, min_inliers, cover_objects,
  // cover_margin, rest_height (defaults above); throws nerp::Error naming the file and key of a
  // bad value.
  static TableEstimateParams from_config(const Config& section);
};

struct TableEstimate {
  Eigen::Isometry3d frame_from_table = Eigen::Isometry3d::Identity();  // table -> input frame
  double size_x = 0, size_y = 0;  // metres, the rectangle's sides along the frame's x and y
  int inliers = 0;                // points within plane_distance of the plane
};

// points: (N, 3) in any frame (the camera's, or the base's with up = base z); non-finite rows
// are ignored. up: the table's up direction in that frame, when known; forward: the base's x
// axis in that frame, when known.
//   requires: params valid.
//   throws:   nerp::Error "no table plane found: ..." when RANSAC finds none or the plane has
//             fewer than min_inliers points.
//   ensures:  frame_from_table is rigid; its z axis is the plane normal, pointing to the camera
//             (the input origin) when up is not given, else within 90 degrees of up; its x axis
//             within 45 degrees of forward projected on the plane when that is given (and over
//             6 degrees from the normal), else size_x >= size_y.
TableEstimate estimate_table(const MatT<float>& points, const std::optional<Eigen::Vector3d>& up,
                             const TableEstimateParams& params,
                             const std::optional<Eigen::Vector3d>& forward = std::nullopt);

// Step 5: `table` grown, keeping its orientation and plane, to the smallest rectangle that holds
// its own and every resting segment's xy bounds widened by cover_margin; the frame re-centred on
// it, its axes kept (so y may become the longer side).
// segments: points (n, 3) in the table's frame (z = height above the plane).
//   requires: params valid.
//   ensures:  the result contains the input rectangle; frame_from_table stays rigid with the same
//             rotation; equal to `table` (bit for bit) when no resting segment leaves it.
TableEstimate cover_resting(const TableEstimate& table, const std::vector<Segment>& segments,
                            const TableEstimateParams& params);

}  // namespace nerp::graph
