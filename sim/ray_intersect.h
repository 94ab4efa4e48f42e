#pragma once
// Exact ray intersection with one convex part (in the part's own frame). Bullet's ray tests
// against convex shapes are approximate, even with kF_UseGjkConvexCastRaytest (docs/design.md
// §13), and a millimetre of depth error would shift every observed centroid the planner
// aims with, so the camera intersects the analytic surfaces itself.
#include <Eigen/Core>

#include "sim/convex_part.h"

namespace nerp::sim {

struct RayHit {
  double t = 0;                                      // ray parameter of the entry point
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit outward normal there (part frame)
};

// Nearest entry of the ray origin + t * dir, t in (t_min, t_max), into the part. dir need not be
// unit. Rays starting inside a part report no hit (the camera is never inside an object).
// Returns false when there is none.
bool intersect_part(const ConvexPart& part, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& dir, double t_min, double t_max, RayHit& hit);

// Slab test of the ray against the box [lo, hi]; on success narrows [t0, t1] to the overlap.
bool intersect_aabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                    const Eigen::Vector3d& origin, const Eigen::Vector3d& inv_dir, double& t0,
                    double& t1);

}  // namespace nerp::sim
