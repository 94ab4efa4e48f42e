#pragma once
// The clouds the Panda executor works with, all observed (never meshes): the other objects'
// clouds, thinned for u_ξ and bounded by spheres (a pair whose spheres are apart skips the
// net), and the held object's cloud in the TCP frame with its bounds. Perception's clouds are
// rows (P, 3) float; the geometry here is columns (3, P) double. Internal to plan/panda_*.cpp.
#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "core/rng.h"
#include "core/tensor.h"
#include "plan/perception.h"

namespace nerp::plan::panda {

struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

// Points (3, P) -> the sphere around their bounding box's centre (P = 0: radius 0 at 0).
Sphere bounding_sphere(const Eigen::Matrix3Xd& p);
Eigen::Matrix3Xd to_columns(const Mat& cloud);  // (P, 3) float -> (3, P) double
Mat to_rows(const Eigen::Matrix3Xd& p);         // (3, P) double -> (P, 3) float
// (min(n, P), 3) a random subset of the rows of cloud (P, 3) (one shuffle of rng); n <= 0, or
// n >= P, keeps all and draws nothing.
Mat thinned(const Mat& cloud, int n, Rng& rng);

// An obstacle cloud for the held object's u_xi test.
struct OtherCloud {
  Mat points;  // (P, 3) table frame, thinned
  Sphere sphere;
};

// The held object as the executor knows it: its observed cloud in the TCP frame.
struct HeldCloud {
  Eigen::Matrix3Xd points;                 // (3, P) TCP frame
  Sphere sphere;                           // TCP frame
  std::array<Eigen::Vector3d, 8> corners;  // of its bounding box, TCP frame
};

// cloud (P, 3) the whole observed cloud (bounds), thin (P', 3) the subset for u_xi; table
// frame; tcp: TCP frame -> table frame at the grasp.
HeldCloud held_cloud(const Mat& cloud, const Mat& thin, const Eigen::Isometry3d& tcp);

// Every cloud of `per` except node `node`'s: the other nodes' current clouds, then the current
// segments without a match (obstacles too); empty clouds left out. Each (P_j, 3), table frame.
std::vector<Mat> obstacle_clouds(const Perceived& per, int node);
// The current segments of `per` without a match (obstacle_clouds' tail), empty ones left out.
std::vector<Mat> unmatched_clouds(const Perceived& per);
// Each cloud thinned to `points` (0: all; one draw of rng each, in order) with its sphere.
std::vector<OtherCloud> other_clouds(const std::vector<Mat>& clouds, int points, Rng& rng);

}  // namespace nerp::plan::panda
