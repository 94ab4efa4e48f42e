#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace nerp::sim {
namespace {

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).norm() < 1e-12;
}

Shape cube(double side) {
  return make_shape(ShapeFamily::kBox, {side, side, side});
}

TEST(World, DistanceBetweenBoxesIsExact) {
  World w(TableSpec{});
  const int a = w.add(cube(0.1), PlanarPose{0, 0, 0});
  const int b = w.add(cube(0.1), PlanarPose{0.13, 0, 0});
  EXPECT_NEAR(w.distance(a, b), 0.03, 2e-5);
  EXPECT_FALSE(w.collides(a, b));
  EXPECT_TRUE(w.collides(a, b, 0.04));  // closer than the asked clearance
  w.set_pose(b, PlanarPose{0.09, 0, 0});
  EXPECT_NEAR(w.distance(a, b), -0.01, 2e-5);  // penetration depth
  EXPECT_TRUE(w.collides(a, b));
  EXPECT_EQ(w.colliding_with(a), std::vector<int>{b});
}

TEST(World, CylinderDistanceFollowsRotation) {
  World w(TableSpec{});
  const int a = w.add(make_shape(ShapeFamily::kCylinder, {0.03, 0.1}), PlanarPose{0, 0, 0});
  const int b = w.add(cube(0.1), PlanarPose{0.1, 0.0, M_PI / 4});
  // The cube's corner points at the cylinder: corner at 0.1 - 0.05 * sqrt(2) from the axis.
  EXPECT_NEAR(w.distance(a, b), 0.1 - 0.05 * std::sqrt(2.0) - 0.03, 3e-4);
}

TEST(World, EllipsoidDistanceIsExact) {
  World w(TableSpec{});
  // Semi-axes (0.06, 0.03, 0.02) standing at the origin; a cube 1 cm beyond its x tip.
  const int e = w.add(make_shape(ShapeFamily::kEllipsoid, {0.06, 0.03, 0.02}), PlanarPose{});
  const int b = w.add(cube(0.04), PlanarPose{0.06 + 0.01 + 0.02, 0, 0});
  EXPECT_NEAR(w.distance(e, b), 0.01, 5e-5);
  w.set_pose(e, PlanarPose{0, 0, M_PI / 2});  // now the short axis points at the cube
  EXPECT_NEAR(w.distance(e, b), 0.04, 5e-5);
  w.set_pose(b, PlanarPose{0.045, 0, 0});  // 5 mm into the ellipsoid's short tip
  EXPECT_NEAR(w.distance(e, b), -0.005, 5e-5);
  EXPECT_TRUE(w.on_table(e));
}

TEST(World, FarObjectsSkipGjk) {
  World w(TableSpec{});
  const int a = w.add(cube(0.05), PlanarPose{-0.3, 0, 0});
  const int b = w.add(cube(0.05), PlanarPose{0.3, 0, 0});
  EXPECT_GT(w.distance(a, b, 0.01), 0.01);
  EXPECT_FALSE(w.collides(a, b));
}

TEST(World, BowlIsConcave) {
  World w(TableSpec{});
  const int bowl = w.add(make_shape(ShapeFamily::kBowl, {0.08, 0.05, 0.005, 0.04}), PlanarPose{});
  // A small cube resting on the bowl's floor is inside the bowl's hull but touches nothing.
  Eigen::Isometry3d inside = PlanarPose{}.isometry();
  inside.translation().z() = 0.006;  // 1 mm above the floor (thickness 5 mm)
  const int c = w.add(cube(0.03), inside);
  EXPECT_FALSE(w.collides(bowl, c));
  // Hull parts carry Bullet's 0.1 mm margin outside their points.
  EXPECT_NEAR(w.distance(bowl, c), 0.001 - 1e-4, 5e-5);
  // Pushed into the wall it collides.
  inside.translation().x() = 0.07;
  inside.translation().z() = 0.03;
  w.set_pose(c, inside);
  EXPECT_TRUE(w.collides(bowl, c));
}

TEST(World, MugHandleCollides) {
  World w(TableSpec{});
  const int mug =
      w.add(make_shape(ShapeFamily::kMug, {0.04, 0.1, 0.005, 0.02, 0.01}), PlanarPose{});
  // A thin box beside the mug on the handle side, clear of the body but not of the handle.
  const int b = w.add(make_shape(ShapeFamily::kBox, {0.01, 0.01, 0.1}), PlanarPose{0.055, 0, 0});
  EXPECT_TRUE(w.collides(mug, b));
  w.set_pose(b, PlanarPose{0, 0.055, 0});  // same radius, away from the handle
  EXPECT_FALSE(w.collides(mug, b));
}

TEST(World, TableBounds) {
  World w(TableSpec{0.6, 0.4, 0.04});
  const int a = w.add(cube(0.1), PlanarPose{0.24, 0, 0});
  EXPECT_TRUE(w.on_table(a));
  EXPECT_FALSE(w.on_table(a, 0.02));             // 0.01 from the edge
  w.set_pose(a, PlanarPose{0.24, 0, M_PI / 4});  // corner now over the edge
  EXPECT_FALSE(w.on_table(a));
  Eigen::Isometry3d sunk = PlanarPose{}.isometry();
  sunk.translation().z() = -0.005;
  w.set_pose(a, sunk);
  EXPECT_FALSE(w.on_table(a));
}

TEST(World, BoundsFollowMoves) {
  World w(TableSpec{});
  const int a = w.add(cube(0.1), PlanarPose{0, 0, 0});
  w.set_pose(a, PlanarPose{0.2, 0.1, 0});
  const auto [lo, hi] = w.bounds(a);
  EXPECT_NEAR(lo.x(), 0.15, 1e-3);
  EXPECT_NEAR(hi.y(), 0.15, 1e-3);
}

TEST(World, AddRemoveIds) {
  World w(TableSpec{});
  const int a = w.add(cube(0.05), PlanarPose{});
  const int b = w.add(cube(0.05), PlanarPose{0.2, 0, 0});
  EXPECT_EQ(a, 1);
  EXPECT_EQ(w.ids(), (std::vector<int>{a, b}));
  w.remove(a);
  EXPECT_FALSE(w.contains(a));
  const int c = w.add(cube(0.05), PlanarPose{});
  EXPECT_EQ(c, 3);  // ids are never reused
  EXPECT_THROW(w.pose(a), Error);
}

TEST(World, SettleRestsOnTable) {
  World w(TableSpec{});
  const int a = w.add(make_shape(ShapeFamily::kCylinder, {0.03, 0.08}), PlanarPose{0.1, 0, 0.5});
  const Eigen::Isometry3d p = w.settle(a);
  EXPECT_NEAR(p.translation().z(), 0.0, 2e-3);
  EXPECT_NEAR(p.translation().x(), 0.1, 5e-3);
  EXPECT_GT(p.linear()(2, 2), 0.999);  // still upright
  EXPECT_TRUE(w.on_table(a));
}

TEST(World, SettleOnAnotherObject) {
  World w(TableSpec{});
  w.add(cube(0.1), PlanarPose{});
  Eigen::Isometry3d above = PlanarPose{}.isometry();
  above.translation().z() = 0.12;
  const int b = w.add(cube(0.04), above);
  const Eigen::Isometry3d p = w.settle(b);
  EXPECT_NEAR(p.translation().z(), 0.1, 3e-3);  // on top of the big cube
}

// A top-down hand pose over (x, y) at height z, closing across the table's x (as
// plan::GraspCandidate::tcp_pose: z down, y the fingers' axis).
Eigen::Isometry3d tcp_across_x(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = Eigen::Vector3d(0, 1, 0);
  t.linear().col(1) = Eigen::Vector3d(1, 0, 0);
  t.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// A 4 x 6 x 8 cm box gripped across its 4 cm with a 5 cm opening, lifted 15 cm in 1 s in 20
// moves; returns the box's offset from where it would be had it moved with the hand.
double lift_slip(const GripParams& p, double* gap = nullptr, Eigen::Isometry3d* end = nullptr) {
  World w(TableSpec{});
  const int a = w.add(make_shape(ShapeFamily::kBox, {0.04, 0.06, 0.08}), PlanarPose{0.1, 0, 0});
  const Eigen::Isometry3d start = w.pose(a);
  Eigen::Isometry3d tcp = tcp_across_x(0.1, 0, 0.04);
  const std::unique_ptr<Grip> g = w.grip(a, tcp, 0.05, Eigen::Vector3d(0.01, 0.01, 0.025), p);
  if (gap) *gap = g->gap();
  for (int i = 0; i < 20; ++i) {
    tcp.translation().z() += 0.15 / 20;
    g->move(tcp, 0.05);
  }
  if (end) *end = g->object_pose();
  EXPECT_TRUE(same_pose(w.pose(a), start)) << "the grip changed the World";
  return (g->object_pose().translation() - (start.translation() + Eigen::Vector3d(0, 0, 0.15)))
      .norm();
}

TEST(World, GripClosesOnTheObjectAndLiftsItByFriction) {
  double gap = 0;
  Eigen::Isometry3d end;
  const double slip = lift_slip(GripParams{}, &gap, &end);
  EXPECT_NEAR(gap, 0.04, 2e-3);  // the fingers stopped at the box's faces
  EXPECT_LT(slip, 5e-3);
  EXPECT_GT(end.linear()(2, 2), 0.99);  // still upright
  // The same grip again, the same bytes.
  Eigen::Isometry3d again;
  lift_slip(GripParams{}, nullptr, &again);
  EXPECT_EQ(end.matrix(), again.matrix());
}

TEST(World, AWeakGripLetsTheObjectFall) {
  GripParams weak;
  weak.force = 0.5;  // 2 x 0.5 N x 0.8 = 0.8 N of friction against 0.2 kg x 9.81 = 1.96 N
  EXPECT_GT(lift_slip(weak), 0.1);
  GripParams slippery;
  slippery.friction = 0.001;
  EXPECT_GT(lift_slip(slippery), 0.1);
}

// A 4 x 6 x 8 cm box gripped across its 4 cm, lifted 5 cm, then moved for 5 s along
// `velocities` (one (linear m/s, angular rad/s about z of the TCP, x and y) per 50 ms move, as
// the Panda's waypoints come); returns the largest offset of the gripped point (the TCP's)
// from where it would be had the box moved with the hand.
double worst_slip(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& velocities) {
  World w(TableSpec{});
  const int a = w.add(make_shape(ShapeFamily::kBox, {0.04, 0.06, 0.08}), PlanarPose{0.1, 0, 0});
  Eigen::Isometry3d tcp = tcp_across_x(0.1, 0, 0.04);
  const std::unique_ptr<Grip> g = w.grip(a, tcp, 0.05, Eigen::Vector3d(0.01, 0.01, 0.025), {});
  for (int i = 0; i < 5; ++i) {
    tcp.translation().z() += 0.01;
    g->move(tcp, 0.05);
  }
  const Eigen::Isometry3d in_hand = tcp.inverse() * g->object_pose();
  const Eigen::Vector3d gripped = in_hand.inverse().translation();  // the TCP, object frame
  double worst = 0;
  for (const auto& [v, w_tcp] : velocities) {
    tcp.translation() += v * 0.05;
    if (w_tcp.norm() > 0)  // a turn about w_tcp for 50 ms
      tcp.linear() = tcp.linear() *
                     Eigen::AngleAxisd(w_tcp.norm() * 0.05, w_tcp.normalized()).toRotationMatrix();
    const Eigen::Isometry3d held = g->move(tcp, 0.05);
    worst = std::max(worst, (held * gripped - tcp * in_hand * gripped).norm());
  }
  return worst;
}

TEST(World, AGripHoldsItsObjectWhileTheHandRests) {
  // Before friction anchors and the fingers' coupling the box crept 3 mm in these 5 s.
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rest(
      100, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_LT(worst_slip(rest), 0.5e-3);
}

TEST(World, AGripHoldsItsObjectThroughJerkyMoves) {
  // Velocities that jump every 50 ms, up to 0.4 m/s and 0.4 rad/s per axis: before the hand's
  // velocity was made continuous, the fingers' coupling and friction anchors, the box slipped
  // 9 mm in the hand.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> jerky;
  for (int i = 0; i < 100; ++i)
    jerky.push_back(
        {Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))});
  EXPECT_LT(worst_slip(jerky), 3e-3);
}

TEST(World, GripParamsAreChecked) {
  World w(TableSpec{});
  const int a = w.add(cube(0.04), PlanarPose{});
  GripParams p;
  p.force = -1;
  try {
    w.grip(a, tcp_across_x(0, 0, 0.02), 0.05, Eigen::Vector3d(0.01, 0.01, 0.025), p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grip.force"), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.grip(a + 1, tcp_across_x(0, 0, 0.02), 0.05, Eigen::Vector3d(0.01, 0.01, 0.025),
                      GripParams{}),
               Error);
}

TEST(World, BadTableIsRejected) {
  try {
    World w(TableSpec{-0.5, 0.6, 0.04});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "table.size_x: expected a positive length in metres, got -0.5");
  }
}

}  // namespace
}  // namespace nerp::sim
