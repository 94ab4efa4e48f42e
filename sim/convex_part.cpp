#include "sim/convex_part.h"

#include <LinearMath/btConvexHullComputer.h>

#include <cmath>
#include <string>

#include "core/error.h"

namespace nerp::sim {
namespace {

// Tessellation of rendering meshes of round primitives.
constexpr int kRoundSegments = 48;

ConvexPart at(ConvexPart p, const Eigen::Vector3d& centre) {
  p.pose = Eigen::Translation3d(centre) * Eigen::Isometry3d::Identity();
  return p;
}

// Face planes (n, d) of the hull of `points`, unit outward n.
Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> hull_planes(const Points3d& points) {
  btConvexHullComputer hull;
  hull.compute(points.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(points.rows()),
               0, 0);
  NERP_CHECK(hull.faces.size() >= 4, "make_hull_part: points must span a volume (got " +
                                         std::to_string(points.rows()) + " points, " +
                                         std::to_string(hull.faces.size()) + " hull faces)");
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> planes(hull.faces.size(), 4);
  auto vtx = [&](int i) {
    const btVector3& v = hull.vertices[i];
    return Eigen::Vector3d(v.x(), v.y(), v.z());
  };
  for (int f = 0; f < hull.faces.size(); ++f) {
    // Newell's method over the face loop: robust for faces with many (near-)collinear vertices.
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    int count = 0;
    do {
      const Eigen::Vector3d a = vtx(e->getSourceVertex()), b = vtx(e->getTargetVertex());
      n += a.cross(b);
      c += a;
      ++count;
      e = e->getNextEdgeOfFace();
    } while (e != first);
    n.normalize();
    c /= count;
    planes.row(f) << n.transpose(), n.dot(c);
  }
  return planes;
}

}  // namespace

std::pair<Eigen::Vector3d, Eigen::Vector3d> ConvexPart::local_bounds() const {
  switch (kind) {
    case PartKind::kBox:
    case PartKind::kEllipsoid:
      return {-dims, dims};
    case PartKind::kSphere:
      return {Eigen::Vector3d::Constant(-dims.x()), Eigen::Vector3d::Constant(dims.x())};
    case PartKind::kCylinder:
    case PartKind::kCone: {
      const double hz = kind == PartKind::kCone ? dims.z() / 2 : dims.z();
      const Eigen::Vector3d h(dims.x(), dims.x(), hz);
      return {-h, h};
    }
    case PartKind::kHull:
      return {points.colwise().minCoeff().transpose(), points.colwise().maxCoeff().transpose()};
  }
  return {};
}

TriangleMesh ConvexPart::mesh() const {
  TriangleMesh m;
  switch (kind) {
    case PartKind::kBox:
      m = box_mesh(dims);
      break;
    case PartKind::kSphere:
      m = ellipsoid_mesh(Eigen::Vector3d::Constant(dims.x()), kRoundSegments, kRoundSegments / 2);
      break;
    case PartKind::kEllipsoid:
      m = ellipsoid_mesh(dims, kRoundSegments, kRoundSegments / 2);
      break;
    case PartKind::kCylinder:
      m = lathe_mesh({{0, -dims.z()}, {dims.x(), -dims.z()}, {dims.x(), dims.z()}, {0, dims.z()}},
                     kRoundSegments);
      break;
    case PartKind::kCone:
      m = lathe_mesh({{0, -dims.z() / 2}, {dims.x(), -dims.z() / 2}, {0, dims.z() / 2}},
                     kRoundSegments);
      break;
    case PartKind::kHull:
      m = convex_hull_mesh(points);
      break;
  }
  TriangleMesh out;
  out.append(m, pose);
  return out;
}

ConvexPart make_box_part(const Eigen::Vector3d& half, const Eigen::Vector3d& centre) {
  ConvexPart p;
  p.kind = PartKind::kBox;
  p.dims = half;
  return at(p, centre);
}

ConvexPart make_sphere_part(double radius, const Eigen::Vector3d& centre) {
  ConvexPart p;
  p.kind = PartKind::kSphere;
  p.dims = Eigen::Vector3d(radius, radius, radius);
  return at(p, centre);
}

ConvexPart make_ellipsoid_part(const Eigen::Vector3d& s, const Eigen::Vector3d& centre) {
  ConvexPart p;
  p.kind = PartKind::kEllipsoid;
  p.dims = s;
  return at(p, centre);
}

ConvexPart make_cylinder_part(double radius, double height, const Eigen::Vector3d& centre) {
  ConvexPart p;
  p.kind = PartKind::kCylinder;
  p.dims = Eigen::Vector3d(radius, radius, height / 2);
  return at(p, centre);
}

ConvexPart make_cone_part(double radius, double height, const Eigen::Vector3d& centre) {
  ConvexPart p;
  p.kind = PartKind::kCone;
  p.dims = Eigen::Vector3d(radius, radius, height);
  return at(p, centre);
}

ConvexPart make_hull_part(const Points3d& points) {
  NERP_CHECK(points.rows() >= 4,
             "make_hull_part: points: expected >= 4 rows, got " + std::to_string(points.rows()));
  ConvexPart p;
  p.kind = PartKind::kHull;
  p.points = points;
  p.planes = hull_planes(points);
  return p;
}

}  // namespace nerp::sim
