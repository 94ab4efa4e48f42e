#include "sim/shape.h"

#include <cmath>
#include <initializer_list>
#include <sstream>
#include <tuple>

#include "core/error.h"

namespace nerp::sim {
namespace {

// Sectors of the hand-made convex decompositions of the bowl and mug. Their rendering meshes use
// the same sectors and heights, so mesh and collision geometry describe one surface.
constexpr int kShellSectors = 24;
constexpr int kBowlBands = 4;
constexpr int kHandleSegments = 6;
constexpr int kRoundSegments = 48;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

[[noreturn]] void bad(ShapeFamily f, const std::string& what) {
  throw Error("make_shape(" + std::string(family_name(f)) + "): " + what);
}

void require(bool ok, ShapeFamily f, const std::string& what) {
  if (!ok) bad(f, what);
}

// Ring of `n` points of radius r at height z, starting at angle 0.
void push_ring(std::vector<Eigen::Vector3d>& pts, double r, double z, int n) {
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    pts.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
}

Points3d to_points(const std::vector<Eigen::Vector3d>& v) {
  Points3d p(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return p;
}

// Convex piece of a thin solid of revolution: sector [k, k+1] of the band between heights z0 and
// z1, radial extent [inner, outer] at each height (inner 0 gives a wedge through the axis).
ConvexPart shell_sector(int k, int sectors, double z0, double in0, double out0, double z1,
                        double in1, double out1) {
  std::vector<Eigen::Vector3d> pts;
  for (int s = k; s <= k + 1; ++s) {
    const double a = 2 * M_PI * s / sectors, c = std::cos(a), si = std::sin(a);
    for (auto [z, ri, ro] : {std::tuple{z0, in0, out0}, std::tuple{z1, in1, out1}}) {
      pts.emplace_back(ro * c, ro * si, z);
      pts.emplace_back(ri * c, ri * si, z);
    }
  }
  return make_hull_part(to_points(pts));
}

void box(Shape& s) {
  const Eigen::Vector3d h(s.params[0] / 2, s.params[1] / 2, s.params[2] / 2);
  s.parts = {make_box_part(h, {0, 0, h.z()})};
}

void cylinder(Shape& s) {
  const double r = s.params[0], h = s.params[1];
  s.parts = {make_cylinder_part(r, h, {0, 0, h / 2})};
}

void ellipsoid(Shape& s) {
  const Eigen::Vector3d a(s.params[0], s.params[1], s.params[2]);
  s.parts = {make_ellipsoid_part(a, {0, 0, a.z()})};
}

void cone(Shape& s) {
  const double r = s.params[0], h = s.params[1];
  s.parts = {make_cone_part(r, h, {0, 0, h / 2})};
}

void bowl(Shape& s) {
  const double R = s.params[0], H = s.params[1], t = s.params[2], rf = s.params[3];
  require(t < H, s.family, "thickness = " + fmt(t) + " must be < height = " + fmt(H));
  require(rf <= R - t, s.family,
          "foot_radius = " + fmt(rf) + " must be <= radius - thickness = " + fmt(R - t));
  // Outer wall r(z) = rf + (R - rf) sin(pi/2 z/H): concave in z, a rounded bowl.
  auto outer = [&](double z) { return rf + (R - rf) * std::sin(M_PI / 2 * z / H); };
  std::vector<double> zs;
  for (int j = 0; j <= kBowlBands; ++j) zs.push_back(t + (H - t) * j / kBowlBands);
  s.parts.clear();
  for (int k = 0; k < kShellSectors; ++k) {
    // Floor: a wedge from the axis out to the wall, z in [0, t].
    s.parts.push_back(shell_sector(k, kShellSectors, 0, 0, rf, t, 0, outer(t)));
    for (int j = 0; j < kBowlBands; ++j)
      s.parts.push_back(shell_sector(k, kShellSectors, zs[j], outer(zs[j]) - t, outer(zs[j]),
                                     zs[j + 1], outer(zs[j + 1]) - t, outer(zs[j + 1])));
  }
  std::vector<ProfilePoint> prof = {{0, 0}, {rf, 0}};
  for (double z : zs) prof.push_back({outer(z), z});
  for (auto it = zs.rbegin(); it != zs.rend(); ++it) prof.push_back({outer(*it) - t, *it});
  prof.push_back({0, t});
  s.mesh = lathe_mesh(prof, kShellSectors);
}

void mug(Shape& s) {
  const double R = s.params[0], H = s.params[1], w = s.params[2], hr = s.params[3],
               ht = s.params[4];
  require(w < R, s.family, "wall = " + fmt(w) + " must be < radius = " + fmt(R));
  require(w < H, s.family, "wall = " + fmt(w) + " must be < height = " + fmt(H));
  require(hr + ht / 2 <= H / 2, s.family,
          "handle_radius + handle_thickness / 2 = " + fmt(hr + ht / 2) +
              " must be <= height / 2 = " + fmt(H / 2));
  s.parts.clear();
  for (int k = 0; k < kShellSectors; ++k) {
    s.parts.push_back(shell_sector(k, kShellSectors, 0, 0, R, w, 0, R));
    s.parts.push_back(shell_sector(k, kShellSectors, w, R - w, R, H, R - w, R));
  }
  s.mesh = lathe_mesh({{0, 0}, {R, 0}, {R, H}, {R - w, H}, {R - w, w}, {0, w}}, kShellSectors);
  // Handle: a square-section half ring in the xz plane, its ends sunk into the wall.
  const double cx = R - w / 2, cz = H / 2, h = ht / 2;
  for (int i = 0; i < kHandleSegments; ++i) {
    std::vector<Eigen::Vector3d> pts;
    for (int e = i; e <= i + 1; ++e) {
      const double phi = -M_PI / 2 + M_PI * e / kHandleSegments;
      const Eigen::Vector3d c(cx + hr * std::cos(phi), 0, cz + hr * std::sin(phi));
      const Eigen::Vector3d radial(std::cos(phi), 0, std::sin(phi));
      for (double u : {-h, h})
        for (double v : {-h, h}) pts.push_back(c + u * radial + Eigen::Vector3d(0, v, 0));
    }
    s.parts.push_back(make_hull_part(to_points(pts)));
    s.mesh.append(s.parts.back().mesh());
  }
}

void bottle(Shape& s) {
  const double rb = s.params[0], hb = s.params[1], hs = s.params[2], rn = s.params[3],
               hn = s.params[4];
  require(rn < rb, s.family, "neck_radius = " + fmt(rn) + " must be < body_radius = " + fmt(rb));
  std::vector<Eigen::Vector3d> shoulder;
  push_ring(shoulder, rb, hb, kRoundSegments);
  push_ring(shoulder, rn, hb + hs, kRoundSegments);
  s.parts = {make_cylinder_part(rb, hb, {0, 0, hb / 2}), make_hull_part(to_points(shoulder)),
             make_cylinder_part(rn, hn, {0, 0, hb + hs + hn / 2})};
  s.mesh =
      lathe_mesh({{0, 0}, {rb, 0}, {rb, hb}, {rn, hb + hs}, {rn, hb + hs + hn}, {0, hb + hs + hn}},
                 kRoundSegments);
}

void irregular(Shape& s) {
  const double h = s.params[0], taper = s.params[1];
  const std::size_t n = (s.params.size() - 2) / 2;
  require(s.params.size() % 2 == 0 && n >= 3, s.family,
          "expected height, taper and >= 3 (x, y) polygon vertices, got " +
              std::to_string(s.params.size()) + " numbers");
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> poly(static_cast<Eigen::Index>(n), 2);
  for (std::size_t i = 0; i < n; ++i)
    poly.row(static_cast<Eigen::Index>(i)) << s.params[2 + 2 * i], s.params[3 + 2 * i];
  for (Eigen::Index i = 0; i < poly.rows(); ++i) {
    const Eigen::Vector2d a = poly.row(i), b = poly.row((i + 1) % poly.rows()),
                          c = poly.row((i + 2) % poly.rows());
    const Eigen::Vector2d u = b - a, v = c - b;
    require(u.x() * v.y() - u.y() * v.x() > 0, s.family,
            "polygon vertex " + std::to_string((i + 1) % poly.rows()) +
                " breaks convexity (vertices must be convex and counter-clockwise)");
  }
  std::vector<Eigen::Vector3d> pts;
  for (Eigen::Index i = 0; i < poly.rows(); ++i) pts.emplace_back(poly(i, 0), poly(i, 1), 0);
  for (Eigen::Index i = 0; i < poly.rows(); ++i)
    pts.emplace_back(taper * poly(i, 0), taper * poly(i, 1), h);
  s.parts = {make_hull_part(to_points(pts))};
  s.mesh = prism_mesh(poly, h, taper);
}

}  // namespace

std::string_view family_name(ShapeFamily f) {
  switch (f) {
    case ShapeFamily::kBox:
      return "box";
    case ShapeFamily::kCylinder:
      return "cylinder";
    case ShapeFamily::kEllipsoid:
      return "ellipsoid";
    case ShapeFamily::kCone:
      return "cone";
    case ShapeFamily::kBowl:
      return "bowl";
    case ShapeFamily::kMug:
      return "mug";
    case ShapeFamily::kBottle:
      return "bottle";
    case ShapeFamily::kIrregular:
      return "irregular";
  }
  return "?";
}

ShapeFamily family_from_name(std::string_view name) {
  std::string valid;
  for (ShapeFamily f : kAllFamilies) {
    if (family_name(f) == name) return f;
    valid += (valid.empty() ? "" : ", ") + std::string(family_name(f));
  }
  throw Error("unknown shape family '" + std::string(name) + "' (expected one of: " + valid + ")");
}

const std::vector<std::string>& param_names(ShapeFamily f) {
  static const std::vector<std::string> names[] = {
      {"size_x", "size_y", "size_z"},
      {"radius", "height"},
      {"semi_x", "semi_y", "semi_z"},
      {"radius", "height"},
      {"radius", "height", "thickness", "foot_radius"},
      {"radius", "height", "wall", "handle_radius", "handle_thickness"},
      {"body_radius", "body_height", "shoulder_height", "neck_radius", "neck_height"},
      {"height", "taper"},
  };
  return names[static_cast<int>(f)];
}

Shape make_shape(ShapeFamily family, const std::vector<double>& params,
                 const Eigen::Vector3f& color) {
  Shape s;
  s.family = family;
  s.params = params;
  s.color = color;
  const auto& names = param_names(family);
  const bool variadic = family == ShapeFamily::kIrregular;
  if (variadic ? params.size() < names.size() : params.size() != names.size())
    bad(family, "expected " + std::to_string(names.size()) + (variadic ? "+" : "") +
                    " parameters, got " + std::to_string(params.size()));
  for (std::size_t i = 0; i < names.size(); ++i)
    require(std::isfinite(params[i]) && params[i] > 0, family,
            names[i] + " = " + fmt(params[i]) + " must be positive");
  for (int c = 0; c < 3; ++c)
    require(color[c] >= 0 && color[c] <= 1, family,
            "color = (" + fmt(color[0]) + ", " + fmt(color[1]) + ", " + fmt(color[2]) +
                ") must lie in [0, 1]");
  switch (family) {
    case ShapeFamily::kBox:
      box(s);
      break;
    case ShapeFamily::kCylinder:
      cylinder(s);
      break;
    case ShapeFamily::kEllipsoid:
      ellipsoid(s);
      break;
    case ShapeFamily::kCone:
      cone(s);
      break;
    case ShapeFamily::kBowl:
      bowl(s);
      break;
    case ShapeFamily::kMug:
      mug(s);
      break;
    case ShapeFamily::kBottle:
      bottle(s);
      break;
    case ShapeFamily::kIrregular:
      irregular(s);
      break;
  }
  // Primitives get their mesh from their single part.
  if (s.mesh.vertices.rows() == 0)
    for (const ConvexPart& p : s.parts) s.mesh.append(p.mesh());
  s.radius = s.mesh.vertices.leftCols<2>().rowwise().norm().maxCoeff();
  s.height = s.mesh.vertices.col(2).maxCoeff();
  return s;
}

}  // namespace nerp::sim
