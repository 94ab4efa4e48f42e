#pragma once
// View-consistent refinement of a node's translation p_T - p_t.
//
// The planner's goal moves execute p_T - p_t, the difference of two partial-view positions.
// When an object is cut by the image border in one view, or hidden differently by its
// neighbours, that difference is biased by centimetres, and the planner stops "at the goal"
// while it is not (README, "Planning, measured"). Both views come from known cameras, so a
// translation can be tested against the other view's depth and segment images directly: a
// point of the current cloud moved by delta must, in the target view, either land on the
// target segment at the depth the camera measured there, lie behind something nearer
// (occluded), or fall outside the image (unknown) -- never in front of the table or another
// object, where the camera would have seen it. The same holds from the target cloud back into
// the current view. The delta with the fewest such contradictions, searched on a grid around
// p_T - p_t, is free of the border and occlusion bias because points the other camera could
// not see do not vote.
#include <vector>

#include <Eigen/Geometry>

#include "core/config.h"
#include "core/tensor.h"
#include "graph/observed_cloud.h"
#include "graph/segment.h"
#include "sim/camera.h"

namespace nerp::plan {

// Where an observation was taken: intrinsics as rendered, pose camera -> table frame (OpenCV
// axes: x right, y down, z forward).
struct ViewGeometry {
  sim::CameraIntrinsics camera;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// An observation as images again: per pixel the measured depth (0: no return) and which
// segment owns the point seen there (-1: table or unsegmented). Built from the cloud, which
// the camera produced pixel by pixel, so every point lands back on its own pixel.
struct LabelImage {
  ViewGeometry view;
  std::vector<float> depth;  // (height * width) camera z, metres; 0 = no return
  std::vector<int> label;    // (height * width) segment index, -1 none
};

// requires: segment indices within cloud (throws nerp::Error otherwise).
LabelImage make_label_image(const graph::ObservedCloud& cloud,
                            const std::vector<graph::Segment>& segments, const ViewGeometry& view);

struct RegistrationParams {
  bool enabled = false;
  double window = 0.04;            // metres: search p_T - p_t +- this in x and y
  double coarse_step = 0.004;      // metres: first grid; then two finer grids around the best
  double depth_tolerance = 0.005;  // metres: a projected point this close to the measured depth
  double unknown_cost = 0.2;       // per point the other view cannot show (hidden, outside)
  int max_points = 300;            // per cloud, evenly strided, to bound the time per node
  int min_votes = 30;              // fewer points seen in both views: keep p_T - p_t
  // Keys: enabled, window, coarse_step, depth_tolerance, unknown_cost, max_points, min_votes.
  static RegistrationParams from_config(const Config& section);
};

struct Registration {
  Vec3 delta0 = Vec3::Zero();  // the translation it started from (p_T - p_t), table frame
  Vec3 delta = Vec3::Zero();   // refined translation (x, y searched; z = delta0.z), table frame
  double cost = 0;             // mean cost per point at delta (0 = every point consistent)
  double cost0 = 0;            // the same at delta0
  int votes = 0;               // points seen consistently or contradicted (not unknown) at delta
  bool refined = false;        // false: too few votes, delta = delta0
};

// The translation taking current segment `current_segment` (cloud `current_points` (P, 3)) to
// target segment `target_segment` (`target_points` (Q, 3)), starting from delta0 (3).
Registration register_translation(const LabelImage& current, int current_segment,
                                  const Mat& current_points, const LabelImage& target,
                                  int target_segment, const Mat& target_points, const Vec3& delta0,
                                  const RegistrationParams& params);

}  // namespace nerp::plan
