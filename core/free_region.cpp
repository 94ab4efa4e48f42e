#include "core/free_region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace nerp {
namespace {

using V2 = Eigen::Vector2d;

// A line of the box: points p with p[axis] == at.
struct Side {
  int axis;
  double at;
};

void circle_circle(const Disc& a, const Disc& b, std::vector<V2>& out) {
  const V2 d = b.centre - a.centre;
  const double l = d.norm();
  if (l < 1e-15 || l > a.radius + b.radius || l < std::abs(a.radius - b.radius)) return;
  const double along = (l * l + a.radius * a.radius - b.radius * b.radius) / (2 * l);
  const double h = std::sqrt(std::max(0.0, a.radius * a.radius - along * along));
  const V2 mid = a.centre + d * (along / l), perp(-d.y() / l, d.x() / l);
  out.push_back(mid + h * perp);
  out.push_back(mid - h * perp);
}

void circle_side(const Disc& c, const Side& s, std::vector<V2>& out) {
  const double off = s.at - c.centre[s.axis];
  if (std::abs(off) > c.radius) return;
  const double h = std::sqrt(c.radius * c.radius - off * off);
  for (const double sign : {1.0, -1.0}) {
    V2 p = c.centre;
    p[s.axis] = s.at;
    p[1 - s.axis] += sign * h;
    out.push_back(p);
  }
}

void check_discs(const std::vector<Disc>& keep_out, const std::string& who) {
  for (const Disc& d : keep_out)
    NERP_CHECK(d.centre.allFinite() && std::isfinite(d.radius) && d.radius >= 0,
               who + ": a keep-out disc has radius " + std::to_string(d.radius));
}

}  // namespace

bool FreeRegion::contains(const V2& p, double tol) const {
  if ((p.array() < lo.array() - tol).any() || (p.array() > hi.array() + tol).any()) return false;
  for (const Disc& d : keep_out)
    if ((p - d.centre).norm() < d.radius - tol) return false;
  return true;
}

double FreeRegion::clearance(const V2& p) const {
  double c = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
  for (const Disc& d : keep_out) c = std::min(c, (p - d.centre).norm() - d.radius);
  return c;
}

std::optional<V2> FreeRegion::widest(double step) const {
  NERP_CHECK(std::isfinite(step) && step > 0,
             "FreeRegion::widest: step must be > 0, got " + std::to_string(step));
  NERP_CHECK(
      lo.allFinite() && hi.allFinite() && (lo.array() <= hi.array()).all() &&
          ((hi - lo).array() <= 1e4 * step).all(),
      "FreeRegion::widest: the box must be finite with lo <= hi and at most 1e4 steps a side");
  check_discs(keep_out, "FreeRegion::widest");
  std::optional<V2> best;
  double best_c = -std::numeric_limits<double>::infinity();
  // Points lo + step * (i, j), i along x first, up to and including hi's side.
  const auto scan = [&](const V2& from, const V2& to, double h) {
    const int nx = static_cast<int>(std::floor((to.x() - from.x()) / h + 1e-9));
    const int ny = static_cast<int>(std::floor((to.y() - from.y()) / h + 1e-9));
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const V2 p = from + h * V2(i, j);
        const double c = clearance(p);
        if (c >= 0 && c > best_c) {
          best = p;
          best_c = c;
        }
      }
  };
  scan(lo, hi, step);
  if (!best) return best;
  const V2 around = *best;
  scan((around.array() - step).max(lo.array()).matrix(),
       (around.array() + step).min(hi.array()).matrix(), step / 8);
  return best;
}

std::optional<V2> FreeRegion::nearest(const V2& q) const {
  NERP_CHECK(lo.allFinite() && hi.allFinite() && q.allFinite() && (lo.array() <= hi.array()).all(),
             "FreeRegion::nearest: the box and the query must be finite with lo <= hi");
  check_discs(keep_out, "FreeRegion::nearest");
  if (contains(q)) return q;
  const Side sides[4] = {{0, lo.x()}, {0, hi.x()}, {1, lo.y()}, {1, hi.y()}};
  std::vector<V2> candidates{
      q.cwiseMax(lo).cwiseMin(hi), lo, hi, {lo.x(), hi.y()}, {hi.x(), lo.y()}};
  for (const Side& s : sides) {
    V2 foot = q;
    foot[s.axis] = s.at;
    candidates.push_back(foot);
  }
  for (std::size_t i = 0; i < keep_out.size(); ++i) {
    const Disc& d = keep_out[i];
    const V2 away = q - d.centre;
    if (away.norm() > 1e-12) {
      candidates.push_back(d.centre + away * (d.radius / away.norm()));
    } else {  // q at the centre: every direction is as near; try a ring of them
      for (int k = 0; k < 16; ++k) {
        const double a = 2 * M_PI * k / 16;
        candidates.push_back(d.centre + d.radius * V2(std::cos(a), std::sin(a)));
      }
    }
    for (std::size_t j = i + 1; j < keep_out.size(); ++j) circle_circle(d, keep_out[j], candidates);
    for (const Side& s : sides) circle_side(d, s, candidates);
  }
  std::optional<V2> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const V2& c : candidates) {
    const double dist = (c - q).norm();
    if (dist < best_d && contains(c, 1e-9)) {
      best = c;
      best_d = dist;
    }
  }
  return best;
}

}  // namespace nerp
