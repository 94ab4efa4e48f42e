#pragma once
// Synthetic observed clouds for the graph tests, so they need no simulator: boxes and cylinders
// of uniform colour standing on a grey table at z = 0, surfaces sampled at a given density with
// Lambert shading (as sim/camera.cpp shades), uint8 colour rounding and optional xyz noise.
// Every visible surface is sampled (no viewpoint), and points inside another solid (a touching
// face) or under a solid (the table beneath it) are left out, as a camera would not see them.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"
#include "graph/observed_cloud.h"

namespace nerp::graph::test {

enum class Solid { kBox, kCylinder };

struct SolidSpec {
  Solid kind = Solid::kBox;
  float x = 0, y = 0, yaw = 0;  // base centre on the table, radians about +z
  float size_x = 0.06f;         // box: full size along its x; cylinder: diameter
  float size_y = 0.06f;         // box: full size along its y; cylinder: unused
  float height = 0.08f;
  Vec3 colour{0.8f, 0.1f, 0.1f};
  std::int32_t id = 1;  // renderer instance id (> 0)
};

struct SceneOptions {
  double density = 60000;  // points per square metre of surface
  double noise = 0;        // xyz Gaussian sigma, metres
  float table_half_x = 0.35f, table_half_y = 0.25f;
};

namespace detail {

inline Eigen::Vector2f to_local(const SolidSpec& s, float x, float y) {
  const float c = std::cos(s.yaw), sn = std::sin(s.yaw), dx = x - s.x, dy = y - s.y;
  return {c * dx + sn * dy, -sn * dx + c * dy};
}

inline bool inside(const SolidSpec& s, const Vec3& p, float margin) {
  if (p.z() > s.height + margin) return false;
  const Eigen::Vector2f l = to_local(s, p.x(), p.y());
  if (s.kind == Solid::kBox)
    return std::abs(l.x()) <= s.size_x / 2 + margin && std::abs(l.y()) <= s.size_y / 2 + margin;
  return l.norm() <= s.size_x / 2 + margin;
}

struct Builder {
  std::vector<Vec3> points, colours;
  std::vector<std::int32_t> ids;
  Vec3 light = Vec3(0.3f, 0.2f, 1.0f).normalized();

  void add(const Vec3& p, const Vec3& normal, const Vec3& colour, std::int32_t id) {
    const float shade = 0.3f + 0.7f * std::max(0.0f, normal.dot(light));
    Vec3 c = colour * shade;
    for (int k = 0; k < 3; ++k) c(k) = std::round(c(k) * 255.0f) / 255.0f;
    points.push_back(p);
    colours.push_back(c);
    ids.push_back(id);
  }
};

inline int count(double area, double density) {
  return static_cast<int>(std::lround(area * density));
}

// Samples `s`'s visible surfaces (top and sides) in its local frame, then places them.
inline void sample_solid(const SolidSpec& s, const std::vector<SolidSpec>& all,
                         const SceneOptions& o, Rng& rng, Builder& b) {
  const float c = std::cos(s.yaw), sn = std::sin(s.yaw);
  auto emit = [&](float lx, float ly, float z, float nx, float ny, float nz) {
    const Vec3 p(s.x + c * lx - sn * ly, s.y + sn * lx + c * ly, z);
    for (const SolidSpec& other : all)
      if (other.id != s.id && inside(other, p, 1e-4f)) return;  // a touching face: hidden
    b.add(p, Vec3(c * nx - sn * ny, sn * nx + c * ny, nz), s.colour, s.id);
  };
  auto u = [&](double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); };
  const float h = s.height;
  if (s.kind == Solid::kBox) {
    const float hx = s.size_x / 2, hy = s.size_y / 2;
    for (int i = count(4.0 * hx * hy, o.density); i > 0; --i)
      emit(u(-hx, hx), u(-hy, hy), h, 0, 0, 1);
    for (int side = 0; side < 4; ++side) {
      const bool along_x = side < 2;  // faces at x = +-hx
      const float sign = side % 2 ? -1.0f : 1.0f;
      const float half = along_x ? hy : hx;
      for (int i = count(2.0 * half * h, o.density); i > 0; --i) {
        const float t = u(-half, half), z = u(0, h);
        if (along_x) {
          emit(sign * hx, t, z, sign, 0, 0);
        } else {
          emit(t, sign * hy, z, 0, sign, 0);
        }
      }
    }
  } else {
    const float r = s.size_x / 2;
    for (int i = count(M_PI * r * r, o.density); i > 0; --i) {
      const float rr = r * std::sqrt(u(0, 1)), a = u(0, 2 * M_PI);
      emit(rr * std::cos(a), rr * std::sin(a), h, 0, 0, 1);
    }
    for (int i = count(2 * M_PI * r * h, o.density); i > 0; --i) {
      const float a = u(0, 2 * M_PI), z = u(0, h);
      emit(r * std::cos(a), r * std::sin(a), z, std::cos(a), std::sin(a), 0);
    }
  }
}

}  // namespace detail

inline ObservedCloud make_scene(const std::vector<SolidSpec>& solids, Rng& rng,
                                const SceneOptions& o = {}) {
  detail::Builder b;
  const Vec3 table_colour(0.55f, 0.52f, 0.48f);
  const int n_table = detail::count(4.0 * o.table_half_x * o.table_half_y, o.density);
  for (int i = 0; i < n_table; ++i) {
    const Vec3 p(static_cast<float>(rng.uniform(-o.table_half_x, o.table_half_x)),
                 static_cast<float>(rng.uniform(-o.table_half_y, o.table_half_y)), 0.0f);
    bool covered = false;
    for (const SolidSpec& s : solids) covered = covered || detail::inside(s, p, 0);
    if (!covered) b.add(p, Vec3(0, 0, 1), table_colour, 0);
  }
  for (const SolidSpec& s : solids) detail::sample_solid(s, solids, o, rng, b);

  ObservedCloud cloud;
  const auto n = static_cast<Index>(b.points.size());
  cloud.points.resize(n, 3);
  cloud.rgb.resize(n, 3);
  for (Index i = 0; i < n; ++i) {
    // Per coefficient: GCC 12 warns falsely (-Warray-bounds) on a Vec3 -> dynamic row copy.
    for (int k = 0; k < 3; ++k) {
      const double jitter = o.noise > 0 ? o.noise * rng.normal() : 0.0;
      cloud.points(i, k) = b.points[i](k) + static_cast<float>(jitter);
      cloud.rgb(i, k) = b.colours[i](k);
    }
  }
  cloud.ids = b.ids;
  return cloud;
}

// Five distinct objects spread over the table; two share a colour and differ in shape.
inline std::vector<SolidSpec> five_objects() {
  return {
      {Solid::kBox, -0.20f, -0.10f, 0.3f, 0.06f, 0.06f, 0.08f, {0.80f, 0.10f, 0.10f}, 1},
      {Solid::kCylinder, 0.00f, -0.12f, 0.0f, 0.07f, 0.07f, 0.10f, {0.10f, 0.70f, 0.20f}, 2},
      {Solid::kBox, 0.20f, -0.08f, -0.5f, 0.08f, 0.05f, 0.05f, {0.15f, 0.25f, 0.85f}, 3},
      {Solid::kCylinder, -0.12f, 0.12f, 0.0f, 0.06f, 0.06f, 0.06f, {0.90f, 0.80f, 0.10f}, 4},
      {Solid::kCylinder, 0.12f, 0.12f, 0.0f, 0.05f, 0.05f, 0.15f, {0.80f, 0.10f, 0.10f}, 5},
  };
}

}  // namespace nerp::graph::test
