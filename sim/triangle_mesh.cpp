#include "sim/triangle_mesh.h"

#include <LinearMath/btConvexHullComputer.h>

#include <cmath>

#include "core/error.h"

namespace nerp::sim {
namespace {

// Collects vertices and faces as growable lists, then packs them into a TriangleMesh.
struct MeshBuilder {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> f;
  int add(double x, double y, double z) {
    v.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    return static_cast<int>(v.size()) - 1;
  }
  void tri(int a, int b, int c) { f.emplace_back(a, b, c); }
  void quad(int a, int b, int c, int d) {  // CCW a-b-c-d
    tri(a, b, c);
    tri(a, c, d);
  }
  TriangleMesh pack() const {
    TriangleMesh m;
    m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
    m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = v[i];
    for (std::size_t i = 0; i < f.size(); ++i) m.faces.row(static_cast<Eigen::Index>(i)) = f[i];
    return m;
  }
};

}  // namespace

void TriangleMesh::append(const TriangleMesh& other, const Eigen::Isometry3d& pose) {
  const Eigen::Index v0 = vertices.rows(), f0 = faces.rows();
  vertices.conservativeResize(v0 + other.vertices.rows(), 3);
  faces.conservativeResize(f0 + other.faces.rows(), 3);
  const Eigen::Isometry3f p = pose.cast<float>();
  for (Eigen::Index i = 0; i < other.vertices.rows(); ++i)
    vertices.row(v0 + i) = (p * Eigen::Vector3f(other.vertices.row(i).transpose())).transpose();
  faces.bottomRows(other.faces.rows()) = other.faces.array() + static_cast<std::int32_t>(v0);
}

TriangleMesh box_mesh(const Eigen::Vector3d& h) {
  MeshBuilder b;
  for (int i = 0; i < 8; ++i)
    b.add((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  b.quad(0, 2, 3, 1);  // -z
  b.quad(4, 5, 7, 6);  // +z
  b.quad(0, 1, 5, 4);  // -y
  b.quad(2, 6, 7, 3);  // +y
  b.quad(0, 4, 6, 2);  // -x
  b.quad(1, 3, 7, 5);  // +x
  return b.pack();
}

TriangleMesh lathe_mesh(const std::vector<ProfilePoint>& profile, int segments) {
  NERP_CHECK(profile.size() >= 2 && segments >= 3,
             "lathe_mesh: need >= 2 profile points, >= 3 segments");
  MeshBuilder b;
  // ring[i][k]: vertex of profile point i at angle k (all k share one vertex on the axis).
  std::vector<std::vector<int>> ring(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const ProfilePoint& p = profile[i];
    if (p.r <= 0) {
      ring[i].assign(static_cast<std::size_t>(segments), b.add(0, 0, p.z));
      continue;
    }
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * M_PI * k / segments;
      ring[i].push_back(b.add(p.r * std::cos(a), p.r * std::sin(a), p.z));
    }
  }
  // The profile runs so that the solid is on its left when walking (r, z) from point i to i+1
  // seen from +theta; this orientation gives outward normals.
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    for (int k = 0; k < segments; ++k) {
      const auto kk = static_cast<std::size_t>(k),
                 kn = static_cast<std::size_t>((k + 1) % segments);
      const int a = ring[i][kk], bb = ring[i][kn], c = ring[i + 1][kn], d = ring[i + 1][kk];
      if (a == bb) {
        if (c != d) b.tri(a, c, d);
      } else if (c == d) {
        b.tri(a, bb, c);
      } else {
        b.quad(a, bb, c, d);
      }
    }
  }
  return b.pack();
}

TriangleMesh ellipsoid_mesh(const Eigen::Vector3d& s, int segments, int rings) {
  std::vector<ProfilePoint> unit;
  for (int j = 0; j <= rings; ++j) {
    const double phi = M_PI * j / rings;  // from the south pole up
    unit.push_back({std::sin(phi), -std::cos(phi)});
  }
  TriangleMesh m = lathe_mesh(unit, segments);
  m.vertices.array().rowwise() *= s.cast<float>().transpose().array();
  return m;
}

TriangleMesh prism_mesh(const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>& poly,
                        double height, double taper) {
  const int k = static_cast<int>(poly.rows());
  NERP_CHECK(k >= 3, "prism_mesh: polygon needs >= 3 vertices");
  MeshBuilder b;
  for (int i = 0; i < k; ++i) b.add(poly(i, 0), poly(i, 1), 0);
  for (int i = 0; i < k; ++i) b.add(taper * poly(i, 0), taper * poly(i, 1), height);
  for (int i = 1; i + 1 < k; ++i) {
    b.tri(0, i + 1, i);          // bottom, facing -z
    b.tri(k, k + i, k + i + 1);  // top, facing +z
  }
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    b.quad(i, j, k + j, k + i);
  }
  return b.pack();
}

TriangleMesh convex_hull_mesh(const Points3d& points) {
  btConvexHullComputer hull;
  hull.compute(points.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(points.rows()),
               0, 0);
  MeshBuilder b;
  for (int i = 0; i < hull.vertices.size(); ++i)
    b.add(hull.vertices[i].x(), hull.vertices[i].y(), hull.vertices[i].z());
  for (int i = 0; i < hull.faces.size(); ++i) {
    // Each face is a CCW edge loop; fan-triangulate it.
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[i]];
    const int v0 = first->getSourceVertex();
    const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace();
    while (e->getTargetVertex() != v0) {
      b.tri(v0, e->getSourceVertex(), e->getTargetVertex());
      e = e->getNextEdgeOfFace();
    }
  }
  return b.pack();
}

}  // namespace nerp::sim
