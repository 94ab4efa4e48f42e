#pragma once
// One convex piece of an object's collision geometry, in the object's frame. Concave objects
// (bowl, mug, bottle) are unions of these. The primitives keep their exact analytic surface, so
// the camera's ray depth and Bullet's collision tests agree with the shape's parameters.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/triangle_mesh.h"

namespace nerp::sim {

enum class PartKind {
  kBox,        // dims = half extents, centred on the part origin
  kSphere,     // dims.x() = radius
  kEllipsoid,  // dims = semi-axes (a, b, c), centred
  kCylinder,   // dims = (radius, unused, half height), axis z, centred
  kCone,       // dims = (base radius, unused, height), axis z, base at -h/2, apex at +h/2
  kHull,       // convex hull of `points`
};

struct ConvexPart {
  PartKind kind = PartKind::kBox;
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();
  Points3d points;  // (P, 3) hull vertices in the part frame (kHull only)
  // Half-spaces n . x <= d of the hull, one row (nx, ny, nz, d) per face, unit normals;
  // filled by make_hull_part for exact ray casting of kHull.
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> planes;  // (F, 4)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();            // part frame -> object frame

  // Axis-aligned bounds of the part in its own frame: (min, max).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> local_bounds() const;
  // Rendering mesh of this part in the object frame.
  TriangleMesh mesh() const;
};

ConvexPart make_box_part(const Eigen::Vector3d& half, const Eigen::Vector3d& centre);
ConvexPart make_sphere_part(double radius, const Eigen::Vector3d& centre);
ConvexPart make_ellipsoid_part(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& centre);
ConvexPart make_cylinder_part(double radius, double height, const Eigen::Vector3d& centre);
ConvexPart make_cone_part(double radius, double height, const Eigen::Vector3d& centre);
// points: (P, 3) in the object frame, P >= 4 and not coplanar; throws nerp::Error otherwise.
ConvexPart make_hull_part(const Points3d& points);

}  // namespace nerp::sim
