#pragma once
// A triangle mesh in an object's frame, for rendering and for storing with a dataset. Collision
// and ray casting use the shape's ConvexParts instead (exact primitives and hulls); the mesh is
// their faithful tessellation.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace nerp::sim {

using Points3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // (P, 3)

struct TriangleMesh {
  Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> vertices;      // (V, 3) metres
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> faces;  // (F, 3) CCW outward

  // Appends `other` moved by `pose` (other's frame -> this frame).
  void append(const TriangleMesh& other,
              const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
};

// A (r, z) profile point for solids of revolution about the z axis.
struct ProfilePoint {
  double r, z;
};

// Axis-aligned box centred at the origin. half: half extents.
TriangleMesh box_mesh(const Eigen::Vector3d& half);
// Solid of revolution of a closed profile polyline (r >= 0), `segments` around the axis.
// Points with r == 0 become single axis vertices.
TriangleMesh lathe_mesh(const std::vector<ProfilePoint>& profile, int segments);
// Ellipsoid with semi-axes (a, b, c) centred at the origin.
TriangleMesh ellipsoid_mesh(const Eigen::Vector3d& semi_axes, int segments, int rings);
// Prism between a bottom polygon at z = 0 and the same polygon scaled by `taper` at z = height.
// polygon: (K, 2) convex, counter-clockwise, around the origin.
TriangleMesh prism_mesh(const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>& polygon,
                        double height, double taper);
// Closed triangle mesh of the convex hull of a set of vertices whose faces are given by the
// hull's planes. points: (P, 3) hull vertices. Used for the rendering mesh of hull parts.
TriangleMesh convex_hull_mesh(const Points3d& points);

}  // namespace nerp::sim
