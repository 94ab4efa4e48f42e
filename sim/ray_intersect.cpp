#include "sim/ray_intersect.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nerp::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest root of a t^2 + 2 b t + c = 0 that lies in (lo, hi), if the ray enters there.
bool entry_root(double a, double b, double c, double lo, double hi, double& t) {
  const double disc = b * b - a * c;
  if (a <= 0 || disc < 0) return false;
  const double s = std::sqrt(disc);
  // Stable form: avoid cancellation between -b and s.
  const double q = b > 0 ? -(b + s) : -(b - s);
  double t0 = q / a, t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > lo && t0 < hi) {
    t = t0;
    return true;
  }
  return false;
}

bool hit_box(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
             double lo, double hi, RayHit& out) {
  double t_enter = -kInf, t_exit = kInf;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (std::abs(o[i]) > h[i]) return false;
      continue;
    }
    double ta = (-h[i] - o[i]) / d[i], tb = (h[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t_enter) {
      t_enter = ta;
      axis = i;
    }
    t_exit = std::min(t_exit, tb);
  }
  if (axis < 0 || t_enter > t_exit || t_enter <= lo || t_enter >= hi) return false;
  out.t = t_enter;
  out.normal = Eigen::Vector3d::Zero();
  out.normal[axis] = d[axis] > 0 ? -1 : 1;
  return true;
}

bool hit_ellipsoid(const Eigen::Vector3d& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   double lo, double hi, RayHit& out) {
  // Scale to the unit sphere; t is unchanged by the scaling.
  const Eigen::Vector3d os = o.cwiseQuotient(s), ds = d.cwiseQuotient(s);
  double t;
  if (!entry_root(ds.squaredNorm(), os.dot(ds), os.squaredNorm() - 1, lo, hi, t)) return false;
  const Eigen::Vector3d p = o + t * d;
  out.t = t;
  out.normal = p.cwiseQuotient(s.cwiseProduct(s)).normalized();
  return true;
}

bool hit_cylinder(double r, double hz, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  double lo, double hi, RayHit& out) {
  bool found = false;
  double best = hi;
  // Side: x^2 + y^2 = r^2 with |z| <= hz.
  double t;
  if (entry_root(d.x() * d.x() + d.y() * d.y(), o.x() * d.x() + o.y() * d.y(),
                 o.x() * o.x() + o.y() * o.y() - r * r, lo, best, t) &&
      std::abs(o.z() + t * d.z()) <= hz) {
    best = t;
    found = true;
    out.normal = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0).normalized();
  }
  // Caps, entered from outside.
  for (double zc : {-hz, hz}) {
    if (d.z() == 0 || (zc > 0) == (d.z() > 0)) continue;
    t = (zc - o.z()) / d.z();
    if (t <= lo || t >= best) continue;
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    if (x * x + y * y > r * r) continue;
    best = t;
    found = true;
    out.normal = Eigen::Vector3d(0, 0, zc > 0 ? 1 : -1);
  }
  out.t = best;
  return found;
}

bool hit_cone(double r, double h, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double lo,
              double hi, RayHit& out) {
  bool found = false;
  double best = hi;
  // Side: x^2 + y^2 = (k (apex - z))^2, k = r / h, for z in [-h/2, h/2].
  const double k = r / h, apex = h / 2;
  const double w0 = apex - o.z(), k2 = k * k;
  const double a = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
  const double b = o.x() * d.x() + o.y() * d.y() + k2 * w0 * d.z();
  const double c = o.x() * o.x() + o.y() * o.y() - k2 * w0 * w0;
  // Both roots of the double cone can matter, so solve without entry_root's a > 0 assumption.
  const double disc = b * b - a * c;
  if (disc >= 0 && a != 0) {
    const double s = std::sqrt(disc);
    for (double t : {(-b - s) / a, (-b + s) / a}) {
      if (t <= lo || t >= best) continue;
      const Eigen::Vector3d p = o + t * d;
      if (p.z() < -apex || p.z() > apex) continue;
      // Keep only points where the ray enters (moves against the outward normal).
      const double rho = std::hypot(p.x(), p.y());
      if (rho == 0) continue;
      const Eigen::Vector3d n(p.x() / rho, p.y() / rho, k);
      if (n.dot(d) >= 0) continue;
      best = t;
      found = true;
      out.normal = n.normalized();
    }
  }
  // Base disk at z = -h/2, entered from below.
  if (d.z() > 0) {
    const double t = (-apex - o.z()) / d.z();
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    if (t > lo && t < best && x * x + y * y <= r * r) {
      best = t;
      found = true;
      out.normal = Eigen::Vector3d(0, 0, -1);
    }
  }
  out.t = best;
  return found;
}

// Cyrus-Beck clipping against the hull's half-spaces.
bool hit_hull(const ConvexPart& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double lo,
              double hi, RayHit& out) {
  double t_enter = -kInf, t_exit = kInf;
  Eigen::Index face = -1;
  for (Eigen::Index f = 0; f < p.planes.rows(); ++f) {
    const Eigen::Vector3d n = p.planes.row(f).head<3>().transpose();
    const double nd = n.dot(d), dist = p.planes(f, 3) - n.dot(o);  // >= 0 inside
    if (nd == 0) {
      if (dist < 0) return false;
      continue;
    }
    const double t = dist / nd;
    if (nd < 0) {
      if (t > t_enter) {
        t_enter = t;
        face = f;
      }
    } else {
      t_exit = std::min(t_exit, t);
    }
    if (t_enter > t_exit) return false;
  }
  if (face < 0 || t_enter <= lo || t_enter >= hi) return false;
  out.t = t_enter;
  out.normal = p.planes.row(face).head<3>().transpose();
  return true;
}

}  // namespace

bool intersect_part(const ConvexPart& part, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    double lo, double hi, RayHit& hit) {
  switch (part.kind) {
    case PartKind::kBox:
      return hit_box(part.dims, o, d, lo, hi, hit);
    case PartKind::kSphere:
    case PartKind::kEllipsoid:
      return hit_ellipsoid(part.dims, o, d, lo, hi, hit);
    case PartKind::kCylinder:
      return hit_cylinder(part.dims.x(), part.dims.z(), o, d, lo, hi, hit);
    case PartKind::kCone:
      return hit_cone(part.dims.x(), part.dims.z(), o, d, lo, hi, hit);
    case PartKind::kHull:
      return hit_hull(part, o, d, lo, hi, hit);
  }
  return false;
}

bool intersect_aabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                    const Eigen::Vector3d& inv_dir, double& t0, double& t1) {
  for (int i = 0; i < 3; ++i) {
    double ta = (lo[i] - o[i]) * inv_dir[i], tb = (hi[i] - o[i]) * inv_dir[i];
    if (ta > tb) std::swap(ta, tb);
    // NaN (0 * inf on a slab boundary) must not widen the interval; std::max/min keep t0/t1.
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace nerp::sim
