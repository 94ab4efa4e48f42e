#pragma once
// Model-free top-down antipodal grasps (paper I, IV-C: the executor grasps from what the camera
// saw, never from a mesh). The input is the chosen object's observed cloud in the table frame,
// usually partial (its top and the sides facing the camera), plus the other objects' clouds.
//
// Method. The footprint's principal axes come from a 2-D PCA of the cloud's xy, refined to the
// direction of least extent (a partial view biases the covariance, the extents much less). The
// candidate closing axes are the minor axis, the major axis, then evenly spaced yaws in between;
// each axis is also tried with the grasp shifted sideways (across the closing axis) in steps.
// Widths and centres come from extents, not means: the midpoint of the points' extent is where
// the object is, while the mean of a partial cloud leans towards the camera. The fingertips go
// about half the object's height below its top (at most the finger length), never below the
// table top plus a clearance. Each open finger leaves `margin` beside the object, or, for an
// object too wide for the stroke with that gap, what the stroke leaves down to `min_margin`. A
// candidate is rejected when the opening it needs exceeds the gripper's stroke, when a finger's
// vertical sweep from above down to the grasp height comes (or the palm's, from the top of the
// fingers up) within a margin of another object's points, or when a finger at the open width would
// sit in the object's own points.
//
// Rim grasps. A bowl (or any open container) is often wider than the stroke across, yet its wall
// is thin: it is grasped by the rim, the closing axis radial, one finger inside the cavity and one
// outside, pinching the wall. An object counts as hollow when the points within rim_band of its
// top (at most a quarter of its height, for shallow bowls) form a ring around the footprint centre
// and there are clearly lower points inside the ring's inner radius (the cavity, as a camera sees
// it from above). Then, for num_rim_rays directions around the centre, the wall's radial extent
// along the ray (the points in a strip under the fingers, from the fingertips up) gives the width;
// the fingertips go only rim_grip_depth below the top, since a sloped inner wall closes in on the
// inside finger further down. Rim grasps pass the same finger, palm and obstacle tests, and score
// rim_penalty below the others, so they are used only when an object has no ordinary grasp.
//
// Conventions. The closing axis is a direction in the table plane, yaw radians from +x, wrapped
// to (-pi/2, pi/2] (the gripper is symmetric, yaw and yaw + pi are the same grasp). "tcp" is the
// point midway between the two fingertips (the bottom faces of the finger boxes).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/tensor.h"
#include "plan/grasp_params.h"
#include "sim/table.h"

namespace nerp::plan {

struct GraspCandidate {
  Vec3d tcp = Vec3d::Zero();  // table frame, midway between the fingertips
  double yaw = 0;             // closing axis direction, radians in (-pi/2, pi/2]
  double opening = 0;         // metres, finger gap before closing = object_width + 2 gap
  double object_width = 0;    // metres, the object's extent along the closing axis
  double score = 0;           // higher is better
  double clearance = 0;      // metres from the hand's sweeps to the nearest other point (inf: none)
  double centre_offset = 0;  // metres from the footprint centre (xy)
  double grip_depth = 0;     // metres of object between the fingers (object top - tcp z)
  bool rim = false;          // a rim grasp: object_width is the wall's, the axis radial

  // Unit closing axis (cos yaw, sin yaw, 0) in the table frame.
  Vec3d axis() const;
  // The gripper pose for the Panda hand: origin at tcp, z pointing down (approach from above),
  // y along the closing axis (the hand's finger axis), x = y cross z.
  Eigen::Isometry3d tcp_pose() const;
};

struct GraspRejection {
  double yaw = 0;     // the candidate's closing axis, radians in (-pi/2, pi/2]
  double offset = 0;  // metres of sideways shift
  std::string reason;
};

struct GraspResult {
  std::vector<GraspCandidate> candidates;  // feasible grasps, best (highest score) first
  std::vector<GraspRejection> rejected;    // in the order tried: minor axis first
  Vec3d footprint_centre = Vec3d::Zero();  // midpoint of the principal-axis extents (z = 0)
  double minor_yaw = 0;                    // refined minor principal axis, (-pi/2, pi/2]

  bool empty() const { return candidates.empty(); }
  // "no grasp: yaw 30.0 deg: opening 0.130 m (width 0.120 m + 2 x 0.005 m gap) exceeds the
  // gripper's 0.080 m; ..." with at most max_reasons of the first rejections (the most promising
  // axes), for the executor's failure message; "3 feasible grasp(s), best yaw ..." when not empty.
  std::string summary(int max_reasons = 3) const;
};

// requires: object (N >= 1, 3) finite, table frame; each others[j] (M_j >= 0, 3) finite;
//   params valid; table valid.
// ensures: every candidate has opening <= max_opening, tcp z >= table_clearance, and no sweep of
//   a finger or the palm within obstacle_margin of an other point; sorted by score descending
//   (stable).
// Throws nerp::Error naming the bad input.
GraspResult plan_grasps(const Mat& object, const std::vector<Mat>& others,
                        const sim::TableSpec& table, const GraspParams& params = {});

// A finger or the palm as an oriented box in the table frame.
struct GripperBox {
  Vec3d centre = Vec3d::Zero();
  Vec3d half_extents = Vec3d::Zero();                      // along the box's own axes below
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // columns: closing axis, across, up

  // (8) corners; bit 0 of the index picks -/+ along the closing axis, bit 1 across, bit 2 up.
  std::array<Vec3d, 8> corners() const;
  // Whether a table-frame point lies inside (boundary included) the box grown by `grow`.
  bool contains(const Vec3d& p, double grow = 0) const;
};

// The two fingers at the candidate's open width and grasp height: [0] on the -axis side, [1] on
// the +axis side. Each spans z in [tcp z, tcp z + finger_length].
std::array<GripperBox, 2> finger_boxes(const GraspCandidate& grasp, const GraspParams& params);
// The palm's footprint from the top of the fingers up: centred over tcp, z in [tcp z +
// finger_length, + palm_height] (palm_height only sizes the box for pictures).
GripperBox palm_box(const GraspCandidate& grasp, const GraspParams& params,
                    double palm_height = 0.06);

}  // namespace nerp::plan
