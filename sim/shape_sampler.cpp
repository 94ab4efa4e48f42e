#include "sim/shape_sampler.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace nerp::sim {
namespace {

// HSV -> RGB with saturated, not-too-dark colours, so objects stand out from the grey table.
Eigen::Vector3f random_color(Rng& rng) {
  const double h = rng.uniform(0, 6), s = rng.uniform(0.5, 1.0), v = rng.uniform(0.45, 1.0);
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return Eigen::Vector3f(static_cast<float>(r + m), static_cast<float>(g + m),
                         static_cast<float>(b + m));
}

// Random convex polygon, counter-clockwise around the origin: radii at jittered angles, then the
// convex hull (monotone chain) of those points. Returns x0, y0, x1, y1, ...
std::vector<double> random_convex_polygon(Rng& rng, double r_lo, double r_hi) {
  const int n = 5 + static_cast<int>(rng.below(5));
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * (i + rng.uniform(-0.3, 0.3)) / n, r = rng.uniform(r_lo, r_hi);
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  std::sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {  // upper hull
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 1e-12) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  std::vector<double> xy;
  for (const auto& p : hull) xy.insert(xy.end(), {p.x(), p.y()});
  return xy;
}

}  // namespace

FamilySplit FamilySplit::from_names(const std::vector<std::string>& train,
                                    const std::vector<std::string>& held_out,
                                    const std::string& key) {
  NERP_CHECK(!train.empty(), key + ".train_families: expected at least one family, got none");
  FamilySplit s;
  s.train.clear();
  s.held_out.clear();
  for (const auto& n : train) s.train.push_back(family_from_name(n));
  for (const auto& n : held_out) {
    const ShapeFamily f = family_from_name(n);
    NERP_CHECK(std::find(s.train.begin(), s.train.end(), f) == s.train.end(),
               key + ": family '" + n + "' is in both train_families and held_out_families");
    s.held_out.push_back(f);
  }
  return s;
}

Shape sample_shape(ShapeFamily family, Rng& rng, const ShapeSamplerParams& params) {
  NERP_CHECK(params.scale > 0,
             "ShapeSamplerParams.scale: expected > 0, got " + std::to_string(params.scale));
  const double k = params.scale;
  auto u = [&](double lo, double hi) { return k * rng.uniform(lo, hi); };
  std::vector<double> p;
  switch (family) {
    case ShapeFamily::kBox:
      p = {u(0.04, 0.12), u(0.04, 0.12), u(0.03, 0.15)};
      break;
    case ShapeFamily::kCylinder:
      p = {u(0.025, 0.05), u(0.04, 0.15)};
      break;
    case ShapeFamily::kEllipsoid: {
      // The vertical semi-axis is the shortest, so resting on the bottom pole is stable.
      const double a = u(0.025, 0.06), b = u(0.025, 0.06);
      p = {a, b, rng.uniform(0.5, 1.0) * std::min(a, b)};
      break;
    }
    case ShapeFamily::kCone:
      p = {u(0.03, 0.06), u(0.05, 0.15)};
      break;
    case ShapeFamily::kBowl: {
      const double r = u(0.05, 0.08), t = u(0.004, 0.008);
      p = {r, u(0.03, 0.06), t, rng.uniform(0.4, 0.7) * (r - t)};
      break;
    }
    case ShapeFamily::kMug: {
      const double h = u(0.07, 0.11), ht = u(0.008, 0.012);
      p = {u(0.03, 0.05), h, u(0.003, 0.006), std::min(u(0.015, 0.025), h / 2 - ht / 2), ht};
      break;
    }
    case ShapeFamily::kBottle: {
      const double rb = u(0.025, 0.04);
      p = {rb, u(0.08, 0.15), u(0.02, 0.04), rng.uniform(0.3, 0.5) * rb, u(0.02, 0.05)};
      break;
    }
    case ShapeFamily::kIrregular: {
      p = {u(0.03, 0.12), rng.uniform(0.6, 1.0)};
      const std::vector<double> poly = random_convex_polygon(rng, k * 0.03, k * 0.06);
      p.insert(p.end(), poly.begin(), poly.end());
      break;
    }
  }
  return make_shape(family, p, random_color(rng));
}

Shape sample_shape(const std::vector<ShapeFamily>& families, Rng& rng,
                   const ShapeSamplerParams& params) {
  NERP_CHECK(!families.empty(), "sample_shape: families: expected at least one, got none");
  return sample_shape(families[rng.below(families.size())], rng, params);
}

}  // namespace nerp::sim
