// FreeRegion::nearest and ::widest against brute-force searches of a fine grid over the box.
#include "core/free_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rng.h"

namespace nerp {
namespace {

using V2 = Eigen::Vector2d;

FreeRegion box(double half_x, double half_y) {
  FreeRegion r;
  r.lo = V2(-half_x, -half_y);
  r.hi = V2(half_x, half_y);
  return r;
}

// The smallest |p - q| over grid points p of the region (step h): within h / sqrt(2) of exact.
double brute_nearest(const FreeRegion& r, const V2& q, double h) {
  double best = std::numeric_limits<double>::infinity();
  for (double x = r.lo.x(); x <= r.hi.x() + 1e-12; x += h)
    for (double y = r.lo.y(); y <= r.hi.y() + 1e-12; y += h)
      if (r.contains({x, y})) best = std::min(best, (V2(x, y) - q).norm());
  return best;
}

// A box of 0.2-0.8 x 0.2-0.6 m with 1-9 discs of radius 2-15 cm centred inside it.
FreeRegion random_region(Rng& rng) {
  FreeRegion r = box(rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.3));
  const int discs = 1 + static_cast<int>(rng.uniform(0, 9));
  for (int k = 0; k < discs; ++k)
    r.keep_out.push_back({V2(rng.uniform(r.lo.x(), r.hi.x()), rng.uniform(r.lo.y(), r.hi.y())),
                          rng.uniform(0.02, 0.15)});
  return r;
}

TEST(FreeRegion, AFreePointIsItsOwnNearest) {
  FreeRegion r = box(0.4, 0.3);
  r.keep_out.push_back({V2(0.1, 0.1), 0.05});
  const V2 q(-0.2, 0.0);
  EXPECT_EQ(*r.nearest(q), q);
}

TEST(FreeRegion, InsideOneDiscGoesRadiallyOut) {
  FreeRegion r = box(0.4, 0.3);
  r.keep_out.push_back({V2(0.0, 0.0), 0.1});
  const V2 p = *r.nearest(V2(0.03, 0.04));
  EXPECT_NEAR(p.x(), 0.06, 1e-12);
  EXPECT_NEAR(p.y(), 0.08, 1e-12);
}

TEST(FreeRegion, OutsideTheBoxIsClamped) {
  const FreeRegion r = box(0.4, 0.3);
  const V2 p = *r.nearest(V2(0.9, -0.1));
  EXPECT_NEAR(p.x(), 0.4, 1e-12);
  EXPECT_NEAR(p.y(), -0.1, 1e-12);
}

TEST(FreeRegion, ACoveredBoxIsEmpty) {
  FreeRegion r = box(0.1, 0.1);
  r.keep_out.push_back({V2(0, 0), 0.2});
  EXPECT_FALSE(r.nearest(V2(0.05, 0)).has_value());
}

TEST(FreeRegion, MatchesBruteForceOnRandomScenes) {
  Rng rng(11);
  const double h = 0.002;
  for (int trial = 0; trial < 60; ++trial) {
    const FreeRegion r = random_region(rng);
    const V2 q(rng.uniform(1.2 * r.lo.x(), 1.2 * r.hi.x()),
               rng.uniform(1.2 * r.lo.y(), 1.2 * r.hi.y()));
    const auto p = r.nearest(q);
    const double brute = brute_nearest(r, q, h);
    if (!p) {
      EXPECT_TRUE(std::isinf(brute)) << "trial " << trial << ": nearest found nothing";
      continue;
    }
    EXPECT_TRUE(r.contains(*p, 1e-9)) << "trial " << trial;
    // In the region (so no nearer than the true nearest) and never farther than any grid point.
    EXPECT_LE((*p - q).norm(), brute + 1e-9) << "trial " << trial;
  }
}

TEST(FreeRegion, TheWidestPointOfAnEmptyBoxIsItsCentreAndOneDiscPushesItToTheFarCorner) {
  FreeRegion r = box(0.4, 0.2);
  const V2 c = *r.widest(0.01);
  EXPECT_NEAR(c.y(), 0.0, 1e-9);  // any x in [-0.2, 0.2] has clearance 0.2
  EXPECT_NEAR(r.clearance(c), 0.2, 1e-9);
  // A disc at the middle: the widest points are then towards the box's short ends.
  r.keep_out.push_back({V2(0, 0), 0.1});
  const V2 w = *r.widest(0.01);
  EXPECT_GT(std::abs(w.x()), 0.2);
  EXPECT_GE(r.clearance(w), 0.0);
  EXPECT_TRUE(r.contains(w));
}

TEST(FreeRegion, WidestIsWithinItsBoundOfBruteForceOnRandomScenes) {
  Rng rng(12);
  const double h = 0.002, step = 0.02;
  for (int trial = 0; trial < 40; ++trial) {
    const FreeRegion r = random_region(rng);
    double brute = -std::numeric_limits<double>::infinity();
    for (double x = r.lo.x(); x <= r.hi.x() + 1e-12; x += h)
      for (double y = r.lo.y(); y <= r.hi.y() + 1e-12; y += h)
        brute = std::max(brute, r.clearance({x, y}));
    const auto w = r.widest(step);
    if (!w) {
      // Nothing of the coarse grid is free: then the region is thin (at most step / sqrt(2) wide).
      EXPECT_LT(brute, step / std::sqrt(2.0) + 1e-9) << "trial " << trial;
      continue;
    }
    EXPECT_TRUE(r.contains(*w)) << "trial " << trial;
    EXPECT_GE(r.clearance(*w), brute - step / std::sqrt(2.0) - 1e-9) << "trial " << trial;
    EXPECT_EQ(*r.widest(step), *w) << "trial " << trial << ": not deterministic";
  }
}

TEST(FreeRegion, RejectsAnInvertedBoxOrANegativeRadius) {
  FreeRegion r = box(0.1, 0.1);
  std::swap(r.lo, r.hi);
  EXPECT_THROW(r.nearest(V2(0, 0)), Error);
  FreeRegion s = box(0.1, 0.1);
  s.keep_out.push_back({V2(0, 0), -1});
  EXPECT_THROW(s.nearest(V2(0, 0)), Error);
  EXPECT_THROW(s.widest(0.01), Error);
  EXPECT_THROW(box(0.1, 0.1).widest(0), Error);
}

}  // namespace
}  // namespace nerp
