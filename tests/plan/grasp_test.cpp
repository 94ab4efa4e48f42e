#include "plan/grasp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "support/test_util.h"

namespace nerp::plan {
namespace {

constexpr double kPi = std::numbers::pi;

// An upright box standing on the table (z = 0) at (x, y) with yaw; size along its own axes.
struct BoxShape {
  double x = 0, y = 0, yaw = 0;
  double sx = 0.05, sy = 0.12, sz = 0.08;
};

// Points sampled uniformly (by area) on the box's top and four side faces (a camera never sees
// the bottom). With `view` non-zero, only faces whose outward normal has a positive dot product
// with `view` (the direction towards the camera) are kept, plus the top: a one-sided view.
// Returns (n', 3), table frame.
Mat sample_box(const BoxShape& box, int n, Rng& rng, const Vec3d& view = Vec3d::Zero()) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(box.yaw, Vec3d::UnitZ()).toRotationMatrix();
  // Faces: outward normal in the box frame and the two half extents spanning it.
  struct Face {
    Vec3d n, u, v;
  };
  const double hx = box.sx / 2, hy = box.sy / 2, hz = box.sz / 2;
  const std::vector<Face> faces{{{0, 0, 1}, {hx, 0, 0}, {0, hy, 0}},
                                {{1, 0, 0}, {0, hy, 0}, {0, 0, hz}},
                                {{-1, 0, 0}, {0, hy, 0}, {0, 0, hz}},
                                {{0, 1, 0}, {hx, 0, 0}, {0, 0, hz}},
                                {{0, -1, 0}, {hx, 0, 0}, {0, 0, hz}}};
  std::vector<double> area;
  double total = 0;
  for (const Face& f : faces) {
    const bool seen = view.isZero() || f.n.z() > 0 || (r * f.n).dot(view) > 0;
    area.push_back(seen ? f.u.norm() * f.v.norm() : 0);
    total += area.back();
  }
  std::vector<Vec3d> pts;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const int count = static_cast<int>(std::lround(n * area[k] / total));
    const Face& f = faces[k];
    const Vec3d c(f.n.x() * hx, f.n.y() * hy, f.n.z() * hz);
    for (int i = 0; i < count; ++i) {
      const Vec3d local = c + rng.uniform(-1, 1) * f.u + rng.uniform(-1, 1) * f.v;
      pts.push_back(r * local + Vec3d(box.x, box.y, hz));
    }
  }
  Mat out(static_cast<Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i)
    out.row(static_cast<Index>(i)) = pts[i].cast<float>().transpose();
  return out;
}

// Points on an upright cylinder's top disc and side. (n', 3), table frame.
Mat sample_cylinder(double x, double y, double radius, double height, int n, Rng& rng) {
  const double top = kPi * radius * radius, side = 2 * kPi * radius * height;
  const int n_top = static_cast<int>(std::lround(n * top / (top + side)));
  Mat out(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = rng.uniform(0, 2 * kPi);
    if (i < n_top) {
      const double rr = radius * std::sqrt(rng.uniform());
      out.row(i) << static_cast<float>(x + rr * std::cos(t)),
          static_cast<float>(y + rr * std::sin(t)), static_cast<float>(height);
    } else {
      out.row(i) << static_cast<float>(x + radius * std::cos(t)),
          static_cast<float>(y + radius * std::sin(t)), static_cast<float>(rng.uniform(0, height));
    }
  }
  return out;
}

// An ellipsoid standing on the table at (x, y) with semi-axes (ax, ay, c): its centre c above
// the table. Points uniform in the parameter angles on the upper 90% of its surface (the camera
// does not see under it). Returns (n, 3), table frame.
Mat sample_ellipsoid(double x, double y, double ax, double ay, double c, int n, Rng& rng) {
  Mat out(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = rng.uniform(0, 2 * kPi), h = rng.uniform(-0.8, 1.0);
    const double r = std::sqrt(1 - h * h);
    out.row(i) << static_cast<float>(x + ax * r * std::cos(t)),
        static_cast<float>(y + ay * r * std::sin(t)), static_cast<float>(c + c * h);
  }
  return out;
}

// A bowl at (x, y) like sim::make_shape's: outer wall r(z) = rf + (R - rf) sin(pi/2 z / H), the
// inner wall `thick` inside it, the rim's top face at z = H, the floor at z = thick. Points are
// sampled about uniformly in z (walls), radius (rim) and area (floor). With `view` non-zero (the
// direction towards the camera), wall points whose outward normal faces away from it are dropped
// (the far outer wall, the near inner wall): a one-sided view. Returns (n', 3), table frame.
Mat sample_bowl(double x, double y, double R, double H, double thick, double rf, int n, Rng& rng,
                const Vec3d& view = Vec3d::Zero()) {
  const auto outer = [&](double z) { return rf + (R - rf) * std::sin(kPi / 2 * z / H); };
  std::vector<Vec3d> pts;
  for (int i = 0; i < n; ++i) {
    const double t = rng.uniform(0, 2 * kPi);
    const Vec3d radial(std::cos(t), std::sin(t), 0);
    const double kind = rng.uniform();
    double r = 0, z = 0;
    Vec3d normal = Vec3d::UnitZ();
    if (kind < 0.15) {  // rim top
      r = rng.uniform(R - thick, R);
      z = H;
    } else if (kind < 0.5) {  // outer wall
      z = rng.uniform(0, H);
      r = outer(z);
      normal = radial;
    } else if (kind < 0.85) {  // inner wall
      z = rng.uniform(thick, H);
      r = outer(z) - thick;
      normal = -radial;
    } else {  // floor
      r = (outer(thick) - thick) * std::sqrt(rng.uniform());
      z = thick;
    }
    if (!view.isZero() && normal.z() == 0 && normal.dot(view) <= 0) continue;
    pts.push_back(Vec3d(x, y, 0) + r * radial + Vec3d(0, 0, z));
  }
  Mat out(static_cast<Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i)
    out.row(static_cast<Index>(i)) = pts[i].cast<float>().transpose();
  return out;
}

// Angle between two closing axes (undirected), radians in [0, pi/2].
double axis_angle(double a, double b) {
  return std::abs(sim::wrap_angle(2 * (a - b))) / 2;
}

double deg(double d) {
  return d * kPi / 180;
}

// Whether any of `points` (M, 3) lies inside a finger box extended upward to z = 10 m (the
// vertical sweep of the approach from above), grown by `grow`.
bool sweep_hits(const GraspCandidate& g, const GraspParams& p, const Mat& points, double grow) {
  for (GripperBox box : finger_boxes(g, p)) {
    const double top = 10;
    const double bottom = box.centre.z() - box.half_extents.z();
    box.centre.z() = (top + bottom) / 2;
    box.half_extents.z() = (top - bottom) / 2;
    for (Index i = 0; i < points.rows(); ++i)
      if (box.contains(points.row(i).transpose().cast<double>(), grow)) return true;
  }
  return false;
}

const sim::TableSpec kTable;

// The checks every rim grasp of a ring centred at `centre` passes: a rim grasp within the
// stroke, its tcp on the rim band (r_lo, r_hi) from the centre, no open finger in `cloud`.
void expect_on_rim(const GraspCandidate& g, const GraspParams& params, const Mat& cloud,
                   const Eigen::Vector2d& centre, double r_lo, double r_hi) {
  EXPECT_TRUE(g.rim);
  EXPECT_LE(g.opening, params.max_opening);
  const double r = (g.tcp.head<2>() - centre).norm();
  EXPECT_GT(r, r_lo) << g.tcp.transpose();
  EXPECT_LT(r, r_hi) << g.tcp.transpose();
  EXPECT_FALSE(sweep_hits(g, params, cloud, 0)) << "an open finger overlaps the object";
}

TEST(Grasp, BoxClosesAlongItsShortSide) {
  Rng rng(1);
  const BoxShape box{0.1, -0.05, deg(30)};
  const Mat cloud = sample_box(box, 3000, rng);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  const GraspCandidate& best = r.candidates[0];
  EXPECT_LT(axis_angle(best.yaw, box.yaw), deg(2)) << best.yaw;
  EXPECT_NEAR(best.object_width, box.sx, 0.002);
  EXPECT_NEAR(best.opening, best.object_width + 2 * params.margin, 1e-9);
  EXPECT_LT((best.tcp.head<2>() - Eigen::Vector2d(box.x, box.y)).norm(), 0.005);
  // Fingertips half the height below the top (half of 8 cm is under the finger length).
  EXPECT_NEAR(best.tcp.z(), box.sz - params.depth_fraction * box.sz, 0.002);
  EXPECT_LT(axis_angle(r.minor_yaw, box.yaw), deg(2));
  EXPECT_LT((r.footprint_centre.head<2>() - Eigen::Vector2d(box.x, box.y)).norm(), 0.003);
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    EXPECT_LE(r.candidates[i].opening, params.max_opening);
    if (i > 0) {
      EXPECT_GE(r.candidates[i - 1].score, r.candidates[i].score);
    }
  }
  // The long axis (12 cm) can never fit the 8 cm gripper.
  bool major_rejected = false;
  for (const GraspRejection& j : r.rejected)
    if (axis_angle(j.yaw, box.yaw + kPi / 2) < deg(1) &&
        j.reason.find("exceeds") != std::string::npos)
      major_rejected = true;
  EXPECT_TRUE(major_rejected);
}

// below_widest: the fingertips go under an ellipsoid's equator (the half-height rule puts them
// at it, where a physical grip squeezes it out downward) and stay where they were on a box.
TEST(Grasp, BelowWidestPutsTheFingertipsUnderTheEquatorAndLeavesABoxAlone) {
  Rng rng(31);
  const Mat egg = sample_ellipsoid(0.05, 0.0, 0.045, 0.03, 0.03, 4000, rng);
  GraspParams below;
  below.below_widest = true;
  const GraspResult plain = plan_grasps(egg, {}, kTable), low = plan_grasps(egg, {}, kTable, below);
  ASSERT_FALSE(plain.empty() || low.empty()) << plain.summary() << low.summary();
  EXPECT_NEAR(plain.candidates[0].tcp.z(), 0.03, 0.002);
  EXPECT_LT(low.candidates[0].tcp.z(), 0.03 - 0.003);
  EXPECT_GT(low.candidates[0].tcp.z(), 0.03 - 0.011);
  const Mat box = sample_box(BoxShape{}, 3000, rng);
  const GraspResult box_plain = plan_grasps(box, {}, kTable),
                    box_low = plan_grasps(box, {}, kTable, below);
  ASSERT_FALSE(box_plain.empty() || box_low.empty());
  EXPECT_EQ(box_low.candidates[0].tcp, box_plain.candidates[0].tcp);
}

TEST(Grasp, CylinderWidthIsItsDiameter) {
  Rng rng(2);
  const Mat cloud = sample_cylinder(-0.15, 0.1, 0.03, 0.12, 3000, rng);
  const GraspResult r = plan_grasps(cloud, {}, kTable);
  ASSERT_FALSE(r.empty()) << r.summary();
  EXPECT_NEAR(r.candidates[0].object_width, 0.06, 0.002);
  EXPECT_LT((r.candidates[0].tcp.head<2>() - Eigen::Vector2d(-0.15, 0.1)).norm(), 0.005);
  // 12 cm tall: half the height is more than the finger length, so the depth is capped.
  EXPECT_NEAR(r.candidates[0].tcp.z(), 0.12 - GraspParams{}.finger_length, 0.002);
}

// The highest of the object's points under the palm's footprint (a box `palm_width` along the
// closing axis, `palm_depth` across, about the TCP), or -inf.
double highest_under_palm(const GraspCandidate& g, const GraspParams& p, const Mat& points) {
  const Vec3d u = g.axis(), v(-u.y(), u.x(), 0);
  double highest = -std::numeric_limits<double>::infinity();
  for (Index i = 0; i < points.rows(); ++i) {
    const Vec3d d = points.row(i).transpose().cast<double>() - g.tcp;
    if (std::abs(d.dot(u)) < p.palm_width / 2 && std::abs(d.dot(v)) < p.palm_depth / 2)
      highest = std::max(highest, static_cast<double>(points(i, 2)));
  }
  return highest;
}

// An object taller than twice the finger length takes the fingers at full length, the palm just
// over its top. Its top is level only in the world: in an estimated table frame it is tilted by
// the plane fit's error (1e-4 rad in the Panda's validation episodes), and under depth noise it is
// rough. A point a micrometre above the band's top used to sit "in the palm" and rule the axis
// out: here 1 (tilted) and 3 (rough) of the level top's 5 grasps were left before the change
// (validation workspace problem 6: 0 grasps in the estimated frame, 5 in the true one). The palm
// now clears the highest point under it, so the fingers go that much less deep.
TEST(Grasp, ATallObjectWithATiltedOrRoughTopKeepsItsGrasps) {
  Rng rng(41);
  const BoxShape box{0.02, -0.03, deg(10), 0.05, 0.07, 0.12};
  const Mat level = sample_box(box, 3000, rng);
  const GraspParams params;
  const GraspResult flat = plan_grasps(level, {}, kTable, params);
  ASSERT_FALSE(flat.empty()) << flat.summary();
  EXPECT_NEAR(flat.candidates[0].tcp.z(), box.sz - params.finger_length, 1e-6);

  const Eigen::Matrix3f tilt =
      Eigen::AngleAxisf(1e-4f, Eigen::Vector3f(0.6f, 0.8f, 0).normalized()).toRotationMatrix();
  Mat tilted = (level * tilt.transpose()).eval();
  Mat rough = level;
  for (Index i = 0; i < rough.rows(); ++i)
    rough(i, 2) += static_cast<float>(rng.uniform(-0.001, 0.001));
  for (const Mat* cloud : {&tilted, &rough}) {
    const GraspResult r = plan_grasps(*cloud, {}, kTable, params);
    ASSERT_FALSE(r.empty()) << r.summary();
    // As many axes as on the level top, the fingertips no deeper than the palm allows.
    EXPECT_EQ(r.candidates.size(), flat.candidates.size());
    for (const GraspCandidate& g : r.candidates)
      EXPECT_GE(g.tcp.z() + params.finger_length, highest_under_palm(g, params, *cloud) - 1e-6);
    EXPECT_NEAR(r.candidates[0].tcp.z(), box.sz - params.finger_length, 0.0015);
  }
}

// A part of the object higher than the fingers' band but under the palm (a handle, a knob) lifts
// the fingertips instead of ruling the grasp out, while enough of the object stays between them.
TEST(Grasp, APartHigherThanTheBandUnderThePalmLiftsTheFingertips) {
  Rng rng(42);
  const BoxShape body{0, 0, 0, 0.05, 0.12, 0.10};
  // A 2 x 1 cm knob 1.2 cm higher than the body, 2.1-3.1 cm along the body's long side from the
  // centre: outside the short-axis grasp's finger band (2 cm with the margin), inside the 6.5 cm
  // deep palm.
  const BoxShape knob{0, 0.026, 0, 0.02, 0.01, 0.112};
  Mat cloud(0, 3);
  for (const Mat& part : {sample_box(body, 3000, rng), sample_box(knob, 300, rng)}) {
    Mat grown(cloud.rows() + part.rows(), 3);
    grown << cloud, part;
    cloud = grown;
  }
  GraspParams params;
  params.num_offsets = 0;  // centred grasps only: the knob sits off the band
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  const GraspCandidate& g = r.candidates[0];
  EXPECT_LT(axis_angle(g.yaw, body.yaw), deg(2)) << g.yaw;
  EXPECT_NEAR(g.tcp.z(), knob.sz - params.finger_length, 0.002);
  EXPECT_NEAR(g.grip_depth, body.sz - g.tcp.z(), 0.002);
}

TEST(Grasp, BoxWiderThanTheGripperHasNoGrasp) {
  Rng rng(3);
  const Mat cloud = sample_box({0, 0, deg(10), 0.09, 0.11, 0.05}, 3000, rng);
  const GraspResult r = plan_grasps(cloud, {}, kTable);
  EXPECT_TRUE(r.empty());
  ASSERT_FALSE(r.rejected.empty());
  EXPECT_NE(r.summary().find("no grasp"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("exceeds"), std::string::npos) << r.summary();
}

// min_margin: a box 7.3 cm across (too wide for the stroke with 5 mm gaps) is taken with the
// gap the stroke leaves, 3.5 mm a side, when min_margin allows it, and not when it asks for 4 mm.
TEST(Grasp, ABoxJustNarrowerThanTheStrokeTakesTheGapThatIsLeft) {
  Rng rng(32);
  const Mat cloud = sample_box({0, 0, deg(20), 0.073, 0.11, 0.06}, 3000, rng);
  GraspParams p;
  p.margin = 0.005;
  const GraspResult wide = plan_grasps(cloud, {}, kTable, p);
  EXPECT_TRUE(wide.empty()) << wide.summary();
  EXPECT_NE(wide.summary().find("2 x 0.005 m gap) exceeds"), std::string::npos) << wide.summary();
  p.min_margin = 0.002;
  const GraspResult tight = plan_grasps(cloud, {}, kTable, p);
  ASSERT_FALSE(tight.empty()) << tight.summary();
  const GraspCandidate& g = tight.candidates[0];
  EXPECT_LT(axis_angle(g.yaw, deg(20)), deg(2)) << g.yaw;
  EXPECT_NEAR(g.object_width, 0.073, 0.002);
  EXPECT_NEAR(g.opening, p.max_opening, 1e-9);
  EXPECT_FALSE(sweep_hits(g, p, cloud, 0)) << "an open finger overlaps the object";
  p.min_margin = 0.004;
  EXPECT_TRUE(plan_grasps(cloud, {}, kTable, p).empty());
  // An object that fits with the full margin keeps it.
  const GraspResult narrow = plan_grasps(sample_box(BoxShape{}, 3000, rng), {}, kTable, p);
  ASSERT_FALSE(narrow.empty());
  EXPECT_NEAR(narrow.candidates[0].opening, narrow.candidates[0].object_width + 2 * p.margin, 1e-9);
}

TEST(Grasp, NeighbourAtTheLongFaceBlocksTheShortAxis) {
  Rng rng(4);
  const BoxShape box{0, 0, deg(30)};
  // A twin box 2 mm beside the long face, i.e. along the box's short (x) axis: no room there
  // for a 2 cm finger plus margins.
  const double gap = 0.002, offset = box.sx + gap;
  const BoxShape twin{offset * std::cos(box.yaw), offset * std::sin(box.yaw), box.yaw};
  const Mat cloud = sample_box(box, 3000, rng);
  const Mat neighbour = sample_box(twin, 3000, rng);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {neighbour}, kTable, params);
  for (const GraspCandidate& g : r.candidates) {
    EXPECT_GT(axis_angle(g.yaw, box.yaw), deg(5)) << "the blocked axis was chosen";
    EXPECT_FALSE(sweep_hits(g, params, neighbour, 0)) << "yaw " << g.yaw;
  }
  ASSERT_FALSE(r.rejected.empty());
  EXPECT_LT(axis_angle(r.rejected[0].yaw, box.yaw), deg(2));
  EXPECT_NE(r.rejected[0].reason.find("other cloud 0"), std::string::npos) << r.rejected[0].reason;
  // The same box alone is grasped along that axis: the neighbour is what blocks it.
  const GraspResult alone = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(alone.empty());
  EXPECT_LT(axis_angle(alone.candidates[0].yaw, box.yaw), deg(2));
}

TEST(Grasp, ShiftsSidewaysPastASmallNeighbour) {
  Rng rng(5);
  const BoxShape box{0, 0, 0};
  // A 3 x 3 x 6 cm box (taller than the 4 cm fingertip height) against the long face (+x side, 3 mm
  // gap), off the middle towards +y: it blocks the centred finger on that side but not one shifted
  // towards -y.
  const BoxShape cube{box.sx / 2 + 0.003 + 0.015, 0.025, 0, 0.03, 0.03, 0.06};
  const Mat cloud = sample_box(box, 3000, rng);
  const Mat neighbour = sample_box(cube, 1500, rng);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {neighbour}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  const GraspCandidate& best = r.candidates[0];
  EXPECT_LT(axis_angle(best.yaw, box.yaw), deg(2));
  EXPECT_LT(best.tcp.y(), -0.005);  // shifted away from the cube
  EXPECT_GT(best.centre_offset, 0.005);
  EXPECT_NEAR(best.object_width, box.sx, 0.002);
  for (const GraspCandidate& g : r.candidates)
    EXPECT_FALSE(sweep_hits(g, params, neighbour, params.obstacle_margin * 0.99));
  // Without the cube the centred grasp wins.
  const GraspResult free = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(free.empty());
  EXPECT_LT(free.candidates[0].centre_offset, 0.003);
}

TEST(Grasp, PalmClearsTallNeighbours) {
  Rng rng(10);
  const BoxShape box{0, 0, 0};
  // A 15 cm tall post 1 cm beyond where the +x finger ends: the fingers pass it, the 20 cm
  // wide hand above them would not.
  const BoxShape post{box.sx / 2 + 0.01 + 0.02 + 0.01 + 0.01, 0, 0, 0.02, 0.04, 0.15};
  const Mat cloud = sample_box(box, 3000, rng);
  const Mat neighbour = sample_box(post, 1500, rng);
  GraspParams params;
  const GraspResult blocked = plan_grasps(cloud, {neighbour}, kTable, params);
  EXPECT_TRUE(blocked.empty()) << blocked.summary();
  EXPECT_NE(blocked.summary().find("hand's sweep"), std::string::npos) << blocked.summary();
  params.palm_width = 0;  // fingers only
  const GraspResult fingers_only = plan_grasps(cloud, {neighbour}, kTable, params);
  ASSERT_FALSE(fingers_only.empty()) << fingers_only.summary();
  EXPECT_LT(axis_angle(fingers_only.candidates[0].yaw, box.yaw), deg(2));
  EXPECT_NEAR(fingers_only.candidates[0].clearance, 0.01, 0.002);
}

TEST(Grasp, PartialViewStillFindsTheCentre) {
  Rng rng(6);
  const BoxShape box{0.05, 0.08, deg(30)};
  // Seen from -x, -y and above: the top and two side faces only.
  const Mat cloud = sample_box(box, 3000, rng, Vec3d(-1, -0.6, 0.8));
  // The partial cloud's mean is pulled towards the visible sides...
  const Eigen::Vector2d mean = cloud.leftCols(2).colwise().mean().transpose().cast<double>();
  EXPECT_GT((mean - Eigen::Vector2d(box.x, box.y)).norm(), 0.005);
  // ...the grasp, placed by extents, is not.
  const GraspResult r = plan_grasps(cloud, {}, kTable);
  ASSERT_FALSE(r.empty()) << r.summary();
  EXPECT_LT((r.candidates[0].tcp.head<2>() - Eigen::Vector2d(box.x, box.y)).norm(), 0.01);
  EXPECT_LT(axis_angle(r.candidates[0].yaw, box.yaw), deg(5));
  EXPECT_NEAR(r.candidates[0].object_width, box.sx, 0.003);
}

TEST(Grasp, LowObjectKeepsTheTableClearance) {
  Rng rng(7);
  const Mat cloud = sample_box({0, 0, deg(-20), 0.04, 0.06, 0.015}, 2000, rng);
  GraspParams params;
  params.table_clearance = 0.009;  // above top - depth = 0.0075: the clearance decides
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  for (const GraspCandidate& g : r.candidates) {
    EXPECT_NEAR(g.tcp.z(), params.table_clearance, 1e-9);
    for (const GripperBox& f : finger_boxes(g, params))
      for (const Vec3d& c : f.corners()) EXPECT_GE(c.z(), params.table_clearance - 1e-9);
  }
  // An 8 mm tall object leaves 3 mm between the clearance and its top: under min_grip_depth.
  params.table_clearance = 0.005;
  const Mat flat = sample_box({0, 0, 0, 0.04, 0.06, 0.008}, 2000, rng);
  const GraspResult none = plan_grasps(flat, {}, kTable, params);
  EXPECT_TRUE(none.empty());
  EXPECT_NE(none.summary().find("grip"), std::string::npos) << none.summary();
}

TEST(Grasp, GripperBoxesSitAtTheOpenWidth) {
  Rng rng(8);
  const Mat cloud = sample_box({0.02, 0.03, deg(75)}, 3000, rng);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty());
  const GraspCandidate& g = r.candidates[0];
  const auto boxes = finger_boxes(g, params);
  // Along the closing axis: finger 0 ends opening/2 before the tcp, finger 1 starts after it.
  double inner0 = -1e9, inner1 = 1e9, zmin = 1e9, zmax = -1e9;
  for (const Vec3d& c : boxes[0].corners()) inner0 = std::max(inner0, (c - g.tcp).dot(g.axis()));
  for (const Vec3d& c : boxes[1].corners()) {
    inner1 = std::min(inner1, (c - g.tcp).dot(g.axis()));
    zmin = std::min(zmin, c.z());
    zmax = std::max(zmax, c.z());
  }
  EXPECT_NEAR(inner1 - inner0, g.opening, 1e-9);
  EXPECT_NEAR(inner0, -g.opening / 2, 1e-9);
  EXPECT_NEAR(zmin, g.tcp.z(), 1e-9);
  EXPECT_NEAR(zmax, g.tcp.z() + params.finger_length, 1e-9);
  EXPECT_TRUE(boxes[1].contains(boxes[1].centre));
  EXPECT_FALSE(boxes[1].contains(g.tcp));
  EXPECT_FALSE(sweep_hits(g, params, cloud, 0)) << "an open finger overlaps the object";
  // The gripper approaches from above with its finger axis along the closing axis.
  const Eigen::Isometry3d pose = g.tcp_pose();
  EXPECT_NEAR(pose.linear().col(2).z(), -1, 1e-12);
  EXPECT_NEAR(pose.linear().col(1).dot(g.axis()), 1, 1e-12);
  EXPECT_NEAR(pose.linear().determinant(), 1, 1e-12);
}

TEST(Grasp, BowlWiderThanTheGripperIsGraspedByItsRim) {
  Rng rng(11);
  // 10 cm across, 4 cm tall, a 5 mm wall: seen from one side at 55 degrees elevation.
  const double x = 0.1, y = -0.05, R = 0.05, H = 0.04, thick = 0.005;
  const double el = deg(55);
  const Vec3d view(-std::cos(el) * std::cos(deg(20)), -std::cos(el) * std::sin(deg(20)),
                   std::sin(el));
  const Mat cloud = sample_bowl(x, y, R, H, thick, 0.025, 4000, rng, view);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  for (const GraspCandidate& g : r.candidates) {
    // On the rim band (the strip's curvature and the wall's slope widen it a little)...
    expect_on_rim(g, params, cloud, {x, y}, R - thick - 0.01, R + 0.002);
    EXPECT_LT(g.object_width, params.max_rim_width);
    // ...closing radially, fingertips shallow below the rim top.
    const Eigen::Vector2d d = g.tcp.head<2>() - Eigen::Vector2d(x, y);
    EXPECT_LT(axis_angle(g.yaw, std::atan2(d.y(), d.x())), deg(3)) << g.yaw;
    EXPECT_NEAR(g.tcp.z(), H - params.rim_grip_depth, 1e-3);
  }
  // Most directions around the rim work, from the seen and the unseen side alike.
  EXPECT_GE(r.candidates.size(), static_cast<std::size_t>(params.num_rim_rays / 2))
      << r.summary(20);
  // Without rim grasps it is too wide.
  GraspParams no_rim = params;
  no_rim.rim_grasps = false;
  const GraspResult none = plan_grasps(cloud, {}, kTable, no_rim);
  EXPECT_TRUE(none.empty());
  EXPECT_NE(none.summary().find("exceeds"), std::string::npos) << none.summary();
}

TEST(Grasp, ShallowBowlIsGraspedByItsRim) {
  Rng rng(15);
  // 9 cm across and only 2.1 cm tall: the floor lies within two 1 cm bands of the rim, so the
  // band shrinks with the height; the fingertips go half the height down at most.
  const double R = 0.045, H = 0.021;
  const Mat cloud = sample_bowl(0, 0, R, H, 0.005, 0.017, 4000, rng, Vec3d(0.5, 0.3, 0.8));
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  for (const GraspCandidate& g : r.candidates) {
    expect_on_rim(g, params, cloud, {0, 0}, R - 0.015, R + 0.002);
    EXPECT_NEAR(g.tcp.z(), H - params.depth_fraction * H, 1e-3);
  }
}

TEST(Grasp, MugIsGraspedByItsRimAboutTheRingsCentre) {
  Rng rng(16);
  // A straight-walled mug 6.6 cm across (too wide with the margins) with a handle at +x: the
  // handle pulls the footprint's extents off the ring's centre, the fitted circle does not.
  const double x = -0.1, y = 0.05, R = 0.033, H = 0.06;
  const Mat body = sample_bowl(x, y, R, H, 0.003, R, 4000, rng, Vec3d(-0.4, -0.3, 0.85));
  const Mat handle = sample_box({x + R + 0.01, y, 0, 0.02, 0.008, 0.03}, 300, rng);
  Mat cloud(body.rows() + handle.rows(), 3);
  cloud << body, handle;
  for (Index i = body.rows(); i < cloud.rows(); ++i) cloud(i, 2) += 0.015f;  // z in [1.5, 4.5] cm
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  for (const GraspCandidate& g : r.candidates) {
    expect_on_rim(g, params, cloud, {x, y}, R - 0.01, R + 0.002);
    const Eigen::Vector2d d = g.tcp.head<2>() - Eigen::Vector2d(x, y);
    EXPECT_LT(axis_angle(g.yaw, std::atan2(d.y(), d.x())), deg(3)) << g.yaw;
  }
}

TEST(Grasp, RimGraspsRankBelowOrdinaryOnes) {
  Rng rng(12);
  // A 6 cm bowl fits the gripper across: the ordinary grasps come first.
  const Mat cloud = sample_bowl(0, 0, 0.03, 0.04, 0.004, 0.02, 4000, rng);
  const GraspResult r = plan_grasps(cloud, {}, kTable);
  ASSERT_FALSE(r.empty()) << r.summary();
  EXPECT_FALSE(r.candidates[0].rim);
  bool seen_rim = false;
  for (const GraspCandidate& g : r.candidates) {
    if (g.rim) seen_rim = true;
    EXPECT_TRUE(g.rim || !seen_rim) << "an ordinary grasp ranked after a rim grasp";
  }
  EXPECT_TRUE(seen_rim);
}

TEST(Grasp, SolidWideCylinderHasNoRimGrasp) {
  Rng rng(13);
  const Mat cloud = sample_cylinder(0.05, 0.05, 0.05, 0.05, 4000, rng);
  const GraspResult r = plan_grasps(cloud, {}, kTable);
  EXPECT_TRUE(r.empty()) << r.summary();
  for (const GraspRejection& j : r.rejected) EXPECT_EQ(j.reason.find("rim"), std::string::npos);
}

TEST(Grasp, NeighbourInTheBowlBlocksTheRimThere) {
  Rng rng(14);
  const double R = 0.05, H = 0.04;
  const Mat cloud = sample_bowl(0, 0, R, H, 0.005, 0.025, 4000, rng);
  // A tall post just outside the rim at +x: no outside finger fits there.
  const Mat post = sample_box({R + 0.012, 0, 0, 0.01, 0.03, 0.1}, 1500, rng);
  const GraspParams params;
  const GraspResult r = plan_grasps(cloud, {post}, kTable, params);
  ASSERT_FALSE(r.empty()) << r.summary();
  for (const GraspCandidate& g : r.candidates) {
    EXPECT_FALSE(sweep_hits(g, params, post, params.obstacle_margin * 0.99));
    EXPECT_GT(std::abs(std::atan2(g.tcp.y(), g.tcp.x())), deg(20)) << g.tcp.transpose();
  }
}

using test::error_of;

TEST(Grasp, BadInputIsAnError) {
  Rng rng(9);
  const Mat cloud = sample_box({}, 500, rng);
  EXPECT_NE(error_of([&] { plan_grasps(Mat(0, 3), {}, kTable); }).find("empty"), std::string::npos);
  Mat nan_cloud = cloud;
  nan_cloud(7, 1) = std::numeric_limits<float>::quiet_NaN();
  const std::string nan_msg = error_of([&] { plan_grasps(nan_cloud, {}, kTable); });
  EXPECT_NE(nan_msg.find("point 7 is not finite"), std::string::npos) << nan_msg;
  const std::string other_msg = error_of([&] {
    plan_grasps(cloud, {Mat(0, 3), nan_cloud}, kTable);
  });
  EXPECT_NE(other_msg.find("other cloud 1"), std::string::npos) << other_msg;
  EXPECT_THROW(plan_grasps(Mat::Zero(5, 2), {}, kTable), ShapeError);
  GraspParams bad;
  bad.max_opening = -0.08;
  const std::string param_msg = error_of([&] { plan_grasps(cloud, {}, kTable, bad); });
  EXPECT_NE(param_msg.find("grasp.max_opening"), std::string::npos) << param_msg;
  bad = GraspParams{};
  bad.num_yaws = 1;
  EXPECT_NE(error_of([&] { plan_grasps(cloud, {}, kTable, bad); }).find("grasp.num_yaws"),
            std::string::npos);
  bad = GraspParams{};
  bad.max_rim_width = 0;
  EXPECT_NE(error_of([&] { plan_grasps(cloud, {}, kTable, bad); }).find("grasp.max_rim_width"),
            std::string::npos);
  bad = GraspParams{};
  bad.num_rim_rays = 0;
  EXPECT_NE(error_of([&] { plan_grasps(cloud, {}, kTable, bad); }).find("grasp.num_rim_rays"),
            std::string::npos);
}

}  // namespace
}  // namespace nerp::plan
