#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "sim/panda_body.h"
#include "sim/panda_ik.h"
#include "sim/panda_kinematics.h"
#include "sim/shape.h"
#include "sim/world.h"

namespace nerp::sim {
namespace {

PandaJoints joints(double a, double b, double c, double d, double e, double f, double g) {
  PandaJoints q;
  q << a, b, c, d, e, f, g;
  return q;
}

PandaJoints ready_pose() {
  return joints(0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4);
}

// Identity base: frames come out in the robot base frame.
PandaKinematics base_frame_kinematics() {
  return PandaKinematics(PandaConfig{Eigen::Isometry3d::Identity()});
}

TEST(PandaKinematics, FlangeAtZeroConfiguration) {
  const PandaFrames f = base_frame_kinematics().forward(PandaJoints::Zero());
  const Eigen::Vector3d p = f[PandaFrame::kFlange].translation();
  EXPECT_NEAR(p.x(), 0.088, 1e-9);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.926, 1e-9);
}

TEST(PandaKinematics, FlangeAtReadyPosePointsDown) {
  const PandaKinematics kin = base_frame_kinematics();
  const PandaFrames f = kin.forward(ready_pose());
  const Eigen::Vector3d p = f[PandaFrame::kFlange].translation();
  EXPECT_NEAR(p.x(), 0.3069, 1e-4);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.5903, 1e-4);
  const Eigen::Isometry3d tcp = f[PandaFrame::kTcp];
  EXPECT_NEAR(tcp.linear().col(2).z(), -1.0, 1e-9);
  // The TCP is 0.1034 m below the flange, and tcp() agrees with forward().
  EXPECT_NEAR(tcp.translation().z(), 0.5903 - 0.1034, 1e-4);
  EXPECT_TRUE(tcp.isApprox(kin.tcp(ready_pose()), 1e-12));
}

TEST(PandaKinematics, BasePoseMovesEveryFrame) {
  Eigen::Isometry3d base =
      Eigen::Translation3d(-0.6, 0.1, 0.02) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  const PandaKinematics moved(PandaConfig{base});
  const PandaKinematics local = base_frame_kinematics();
  Rng rng(3);
  const PandaJoints q = PandaIk::random_joints(rng);
  const PandaFrames a = moved.forward(q), b = local.forward(q);
  for (int i = 0; i < kPandaFrameCount; ++i) {
    const Eigen::Vector3d p = base * b.frame[i].translation();
    const Eigen::Matrix3d r = base.linear() * b.frame[i].linear();
    EXPECT_LT((a.frame[i].translation() - p).norm(), 1e-12) << "frame " << i;
    EXPECT_LT((a.frame[i].linear() - r).norm(), 1e-12) << "frame " << i;
  }
}

TEST(PandaKinematics, JacobianMatchesCentralDifferences) {
  const PandaKinematics kin(PandaConfig{Eigen::Translation3d(-0.5, 0.2, 0) *
                                        Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ())});
  Rng rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const PandaJoints q = PandaIk::random_joints(rng);
    const PandaJacobian jac = kin.jacobian(q);
    const Eigen::Isometry3d t0 = kin.tcp(q);
    for (int j = 0; j < kPandaDof; ++j) {
      PandaJoints qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Isometry3d tp = kin.tcp(qp), tm = kin.tcp(qm);
      const Eigen::Vector3d dp = (tp.translation() - tm.translation()) / (2 * h);
      // Angular velocity from dR/dq R^T (skew-symmetric).
      const Eigen::Matrix3d w = (tp.linear() - tm.linear()) / (2 * h) * t0.linear().transpose();
      const Eigen::Vector3d dw(w(2, 1), w(0, 2), w(1, 0));
      EXPECT_LT((jac.block<3, 1>(0, j) - dp).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j;
      EXPECT_LT((jac.block<3, 1>(3, j) - dw).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j;
    }
  }
}

TEST(PandaKinematics, LimitsAndClamp) {
  const PandaJoints& lo = PandaKinematics::lower_limits();
  const PandaJoints& hi = PandaKinematics::upper_limits();
  EXPECT_TRUE((lo.array() < hi.array()).all());
  EXPECT_DOUBLE_EQ(hi[3], -0.0698);
  EXPECT_DOUBLE_EQ(lo[5], -0.0175);
  EXPECT_DOUBLE_EQ(PandaKinematics::velocity_limits()[3], 2.175);
  EXPECT_DOUBLE_EQ(PandaKinematics::velocity_limits()[4], 2.61);
  EXPECT_FALSE(PandaKinematics::within_limits(PandaJoints::Zero()));  // joint 4 must bend
  EXPECT_TRUE(PandaKinematics::within_limits(ready_pose()));
  PandaJoints q = ready_pose();
  q[0] = 4.0;
  q[3] = -3.5;
  const PandaJoints c = PandaKinematics::clamp(q);
  EXPECT_DOUBLE_EQ(c[0], hi[0]);
  EXPECT_DOUBLE_EQ(c[3], lo[3]);
  EXPECT_DOUBLE_EQ(c[1], q[1]);
  EXPECT_TRUE(PandaKinematics::within_limits(c));
  EXPECT_TRUE(PandaKinematics::within_limits(q + PandaJoints::Zero(), 1.2));
}

TEST(PandaIk, RoundTripOnRandomReachablePoses) {
  const PandaKinematics kin;
  const PandaIk ik(kin);
  Rng poses(5), restarts(6);
  const int n = 1000;
  int good = 0;
  std::vector<double> first_start_us;
  double total_us = 0, worst_us = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d target = kin.tcp(PandaIk::random_joints(poses));
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = ik.solve(target, restarts);
    const auto t1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    total_us += us;
    worst_us = std::max(worst_us, us);
    if (r.restarts == 0) first_start_us.push_back(us);
    const auto [pos, ang] = PandaIk::pose_error(kin.tcp(r.q), target);
    EXPECT_TRUE(PandaKinematics::within_limits(r.q)) << "pose " << i;
    EXPECT_NEAR(pos, r.position_error, 1e-9);
    if (pos <= 1e-3 && ang <= M_PI / 180) ++good;
    if (r.success) {
      EXPECT_LE(pos, ik.options().position_tolerance + 1e-12);
      EXPECT_LE(ang, ik.options().angle_tolerance + 1e-12);
    }
  }
  EXPECT_GE(good, 990) << good << " of " << n << " within 1 mm and 1 degree";
  std::sort(first_start_us.begin(), first_start_us.end());
  ASSERT_FALSE(first_start_us.empty());
  std::printf(
      "IK: %d of %d within 1 mm / 1 deg; %zu solved without restart, median %.1f us; "
      "all solves: mean %.1f us, worst %.1f us\n",
      good, n, first_start_us.size(), first_start_us[first_start_us.size() / 2], total_us / n,
      worst_us);
}

TEST(PandaIk, SeedGivesContinuousSolutions) {
  const PandaKinematics kin;
  const PandaIk ik(kin);
  Rng rng(9);
  PandaJoints q = ready_pose();
  Eigen::Isometry3d target = kin.tcp(q);
  // A straight 20 cm line in 1 cm steps: each solve starts from the last solution.
  for (int step = 0; step < 20; ++step) {
    target.translation() += Eigen::Vector3d(0.01, 0.005, -0.003);
    const IkResult r = ik.solve(target, q, rng);
    ASSERT_TRUE(r.success) << "step " << step;
    EXPECT_EQ(r.restarts, 0);
    EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 0.1) << "step " << step;
    q = r.q;
  }
}

TEST(PandaIk, RespectsJointLimits) {
  const PandaKinematics kin;
  const PandaIk ik(kin);
  Rng rng(12);
  // Targets near the limits, and seeds outside them: results stay inside.
  for (int i = 0; i < 50; ++i) {
    PandaJoints q = PandaIk::random_joints(rng);
    q[3] = PandaKinematics::upper_limits()[3] - 0.01;  // almost straight elbow
    const Eigen::Isometry3d target = kin.tcp(q);
    PandaJoints seed = PandaJoints::Constant(5.0);
    const IkResult r = ik.solve(target, seed, rng);
    EXPECT_TRUE(PandaKinematics::within_limits(r.q)) << r.q.transpose();
  }
}

TEST(PandaIk, UnreachablePoseFailsCleanly) {
  const PandaKinematics kin;
  const PandaIk ik(kin);
  Rng rng(13);
  Eigen::Isometry3d target = kin.tcp(ready_pose());
  target.translation() += Eigen::Vector3d(2.0, 0, 0);
  const IkResult r = ik.solve(target, rng);
  EXPECT_FALSE(r.success);
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_EQ(r.restarts, ik.options().max_restarts);
  EXPECT_TRUE(PandaKinematics::within_limits(r.q));
}

TEST(PandaIk, DeterministicForSameRngState) {
  const PandaKinematics kin;
  const PandaIk ik(kin);
  Rng poses(21);
  const Eigen::Isometry3d target = kin.tcp(PandaIk::random_joints(poses));
  Rng a(4), b(4);
  const IkResult ra = ik.solve(target, a), rb = ik.solve(target, b);
  EXPECT_EQ(ra.q, rb.q);
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(PandaIk, RejectsBadOptions) {
  IkOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(PandaIk(PandaKinematics(), o), Error);
}

// Distance from p to the segment a-b.
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool inside_arm(const PandaGeometry& g, const Eigen::Vector3d& p) {
  for (const PandaCapsule& c : g.capsules)
    if (segment_distance(p, c.a, c.b) <= c.radius + 1e-12) return true;
  for (const PandaBox& b : g.fingers)
    if (((b.pose.inverse() * p).cwiseAbs() - b.half).maxCoeff() <= 1e-12) return true;
  return false;
}

// A TCP pose pointing straight down (TCP z = -z) at p, fingers closing along the table's y.
Eigen::Isometry3d down_at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  t.translation() = p;
  return t;
}

PandaJoints solve_down(const PandaKinematics& kin, const Eigen::Vector3d& p) {
  Rng rng(77);
  const IkResult r = PandaIk(kin).solve(down_at(p), ready_pose(), rng);
  EXPECT_TRUE(r.success) << "no IK for " << p.transpose();
  return r.q;
}

Shape box_shape(double sx, double sy, double sz) {
  return make_shape(ShapeFamily::kBox, {sx, sy, sz});
}

TEST(PandaBody, FingerSeparationFollowsOpening) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  const PandaFrames f = kin.forward(ready_pose());
  const Eigen::Isometry3d hand_inv = f[PandaFrame::kHand].inverse();
  for (const double opening : {0.0, 0.03, 0.08}) {
    const PandaGeometry g = body.geometry(ready_pose(), opening);
    const Eigen::Vector3d c0 = hand_inv * g.fingers[0].pose.translation();
    const Eigen::Vector3d c1 = hand_inv * g.fingers[1].pose.translation();
    // Inner faces `opening` apart along the hand's y, symmetric about the TCP.
    EXPECT_NEAR((c1.y() - g.fingers[1].half.y()) - (c0.y() + g.fingers[0].half.y()), opening,
                1e-12);
    EXPECT_NEAR(c0.y() + c1.y(), 0, 1e-12);
    // Fingertips reach the TCP.
    const Eigen::Vector3d tip = g.fingers[0].pose * Eigen::Vector3d(0, 0, g.fingers[0].half.z());
    EXPECT_NEAR((f[PandaFrame::kTcp].inverse() * tip).z(), 0, 1e-12);
  }
  EXPECT_THROW(body.geometry(ready_pose(), 0.09), Error);
  EXPECT_THROW(body.geometry(ready_pose(), -0.01), Error);
}

TEST(PandaBody, CapsulesCoverTheChain) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  Rng rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    const PandaJoints q = PandaIk::random_joints(rng);
    const PandaFrames f = kin.forward(q);
    const PandaGeometry g = body.geometry(f, 0.04);
    for (const PandaCapsule& c : g.capsules) {
      EXPECT_GE(c.radius, 0.04);
      EXPECT_LE(c.radius, 0.06);
    }
    // Joint origins, the flange, the hand and the fingertips, joined by straight lines.
    const std::vector<Eigen::Vector3d> chain = {
        f[PandaFrame::kBase] * Eigen::Vector3d(0, 0, 0.06),
        f[PandaFrame::kJ2].translation(),
        f[PandaFrame::kJ3].translation(),
        f[PandaFrame::kJ4].translation(),
        f[PandaFrame::kJ4] * Eigen::Vector3d(-0.0825, 0, 0),
        f[PandaFrame::kJ5].translation(),
        f[PandaFrame::kJ7].translation(),
        f[PandaFrame::kFlange].translation(),
        f[PandaFrame::kHand] * Eigen::Vector3d(0, 0.03, 0.06),
        f[PandaFrame::kTcp] * Eigen::Vector3d(0, 0.03, 0)};
    for (std::size_t i = 0; i + 1 < chain.size(); ++i)
      for (int k = 0; k <= 20; ++k) {
        const Eigen::Vector3d p = chain[i] + (chain[i + 1] - chain[i]) * (k / 20.0);
        EXPECT_TRUE(inside_arm(g, p)) << "segment " << i << " at " << k / 20.0;
      }
    for (int i = 0; i < kPandaSolidCount; ++i) EXPECT_TRUE(g.bounds.contains(g.solid_bounds[i]));
  }
}

TEST(PandaBody, WorldCapsuleAndBoxDistancesAreExact) {
  World w(TableSpec{});
  const int cube = w.add(box_shape(0.1, 0.1, 0.1), PlanarPose{});  // x, y in +-0.05, z in [0, 0.1]
  const Eigen::Vector3d up(0, 0, 0.2);
  Eigen::Vector3d a(0.2, 0, 0.05);
  EXPECT_NEAR(w.capsule_distance(cube, a, a + up, 0.05, 0.2), 0.2 - 0.05 - 0.05, 2e-5);
  a.x() = 0.08;  // 2 cm into the cube's +x face
  EXPECT_NEAR(w.capsule_distance(cube, a, a + up, 0.05, 0.2), -0.02, 2e-5);
  a.x() = 0.5;
  EXPECT_GT(w.capsule_distance(cube, a, a + up, 0.05, 0.1), 0.1);  // culled: a lower bound
  const Eigen::Isometry3d box(Eigen::Translation3d(0, 0, 0.13));   // 1 cm half height: 2 cm gap
  EXPECT_NEAR(w.box_distance(cube, box, Eigen::Vector3d(0.02, 0.02, 0.01), 0.1), 0.02, 2e-5);
  EXPECT_THROW(w.capsule_distance(cube, a, a + up, 0, 0.1), Error);
}

TEST(PandaBody, BoxOnALinkCollidesAndGapIsExact) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  World w(TableSpec{});
  const PandaGeometry g = body.geometry(ready_pose(), 0.04);
  // A 4 cm cube centred on the upper arm's axis.
  // The upper arm: link 3's long capsule (shoulder to J3, 0.316 m).
  const auto upper_it = std::find_if(g.capsules.begin(), g.capsules.end(), [](const auto& c) {
    return c.link == 3 && (c.b - c.a).norm() > 0.3;
  });
  ASSERT_NE(upper_it, g.capsules.end());
  const PandaCapsule& upper = *upper_it;
  const Eigen::Vector3d mid = (upper.a + upper.b) / 2;
  const int on_link =
      w.add(box_shape(0.04, 0.04, 0.04),
            Eigen::Isometry3d(Eigen::Translation3d(mid - Eigen::Vector3d(0, 0, 0.02))));
  const PandaDistance hit = PandaBody::world_distance(g, w);
  EXPECT_LT(hit.distance, 0);
  EXPECT_EQ(hit.object, on_link);
  w.remove(on_link);
  // A tall block under the TCP: only the fingertips face its top.
  const Eigen::Vector3d tcp = kin.tcp(ready_pose()).translation();
  const int block = w.add(box_shape(0.1, 0.1, 0.4), PlanarPose{tcp.x(), tcp.y(), 0});
  const PandaDistance gap = PandaBody::world_distance(g, w);
  EXPECT_NEAR(gap.distance, tcp.z() - 0.4, 2e-5);
  EXPECT_EQ(gap.object, block);
  EXPECT_GE(gap.solid, kPandaCapsuleCount);  // a finger
  // Moved 1 m away it is culled: no object within reach, the distance a lower bound.
  w.set_pose(block, PlanarPose{tcp.x() + 1.0, tcp.y(), 0});
  const PandaDistance none = PandaBody::world_distance(g, w);
  EXPECT_EQ(none.object, -1);
  EXPECT_GT(none.distance, PandaQuery{}.max_distance);
}

TEST(PandaBody, ExcludesTheHeldObjectAndNamesTheNearest) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  const PandaJoints q = solve_down(kin, Eigen::Vector3d(0, 0, 0.03));
  const PandaGeometry g = body.geometry(q, 0.06);
  World w(TableSpec{});
  const int held = w.add(box_shape(0.04, 0.04, 0.06), PlanarPose{0, 0, 0});  // between the fingers
  const int other = w.add(box_shape(0.04, 0.04, 0.06), PlanarPose{0.15, 0, 0});
  PandaQuery query;
  const PandaDistance with_held = PandaBody::world_distance(g, w, query);
  EXPECT_EQ(with_held.object, held);
  EXPECT_LE(with_held.distance, 0.01);
  query.exclude_id = held;
  const PandaDistance d = PandaBody::world_distance(g, w, query);
  EXPECT_EQ(d.object, other);
  EXPECT_GT(d.distance, 0.03);
  EXPECT_LT(d.distance, 0.13);
  // Per object: the same nearest, and one entry per object measured.
  std::vector<PandaDistance> each;
  const PandaDistance again = PandaBody::world_distance(g, w, query, &each);
  ASSERT_EQ(each.size(), 1u);
  EXPECT_EQ(each[0].object, other);
  EXPECT_DOUBLE_EQ(each[0].distance, d.distance);
  EXPECT_DOUBLE_EQ(again.distance, d.distance);
  query.exclude_id = 0;
  PandaBody::world_distance(g, w, query, &each);
  ASSERT_EQ(each.size(), 2u);
  EXPECT_EQ(each[0].object, held);
  EXPECT_EQ(each[1].object, other);
  EXPECT_NEAR(each[1].distance, d.distance, 1e-12);
}

TEST(PandaBody, TableDistanceBelowTheFingers) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  const TableSpec table;
  PandaQuery query;
  query.include_base = false;
  for (const double height : {0.05, 0.01, -0.005}) {
    const PandaJoints q = solve_down(kin, Eigen::Vector3d(0.05, 0.02, height));
    const PandaDistance d = PandaBody::table_distance(body.geometry(q, 0.08), table, query);
    // The fingertips end at the TCP; IK puts the TCP within 0.1 mm of the asked height.
    EXPECT_NEAR(d.distance, height, 2e-4) << "TCP height " << height;
    EXPECT_EQ(d.object, 0);
    EXPECT_GE(d.solid, kPandaCapsuleCount);
  }
}

TEST(PandaBody, BaseBesideTheTableIsMeasuredByGjk) {
  const PandaKinematics kin;  // base 0.1 m behind the table's -x edge
  const PandaBody body(kin);
  const PandaGeometry g = body.geometry(ready_pose(), 0.04);
  const PandaDistance d = PandaBody::table_distance(g, TableSpec{});
  // The base's lowest sphere (centre 6 cm up, 10 cm behind the edge, radius 6 cm) is nearest.
  // GJK on a capsule (its whole radius is Bullet's margin) against a box stops within ~5e-5 m.
  EXPECT_NEAR(d.distance, std::hypot(0.1, 0.06) - 0.06, 1e-4);
  EXPECT_LT(d.solid, kPandaCapsuleCount);
  EXPECT_LE(g.capsules[d.solid].link, 1);
  PandaQuery no_base;
  no_base.include_base = false;
  const PandaDistance arm = PandaBody::table_distance(g, TableSpec{}, no_base);
  EXPECT_EQ(arm.object, -1);  // the hand is ~0.4 m up
  EXPECT_GT(arm.distance, no_base.max_distance);
}

TEST(PandaBody, SceneQueryTiming) {
  const PandaKinematics kin;
  const PandaBody body(kin);
  World w(TableSpec{});
  // Five objects around a low grasp pose, so the fingers and the hand reach GJK with several.
  w.add(box_shape(0.05, 0.05, 0.08), PlanarPose{0.0, 0.1, 0.3});
  w.add(make_shape(ShapeFamily::kCylinder, {0.03, 0.1}), PlanarPose{0.08, -0.05, 0});
  w.add(box_shape(0.04, 0.06, 0.05), PlanarPose{-0.08, 0.0, 0.5});
  w.add(make_shape(ShapeFamily::kEllipsoid, {0.04, 0.03, 0.03}), PlanarPose{0.0, -0.12, 0});
  w.add(make_shape(ShapeFamily::kBowl, {0.08, 0.05, 0.005, 0.04}), PlanarPose{-0.2, 0.15, 0});
  const PandaJoints q = solve_down(kin, Eigen::Vector3d(0, 0, 0.12));
  const int n = 2000;
  std::vector<double> us(n);
  double sink = 0;
  for (int i = 0; i < n; ++i) {
    PandaJoints qi = q;
    qi[0] += 1e-4 * (i % 7);  // vary the pose a little so nothing can be cached
    const auto t0 = std::chrono::steady_clock::now();
    const PandaGeometry g = body.geometry(qi, 0.05);
    sink += PandaBody::scene_distance(g, w).distance;
    const auto t1 = std::chrono::steady_clock::now();
    us[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  EXPECT_TRUE(std::isfinite(sink));
  // The same with every object measured (per_object turns off the culling by the best so far).
  std::vector<double> us_each(n);
  std::vector<PandaDistance> each;
  for (int i = 0; i < n; ++i) {
    PandaJoints qi = q;
    qi[0] += 1e-4 * (i % 7);
    const auto t0 = std::chrono::steady_clock::now();
    const PandaGeometry g = body.geometry(qi, 0.05);
    sink += PandaBody::world_distance(g, w, PandaQuery{}, &each).distance;
    const auto t1 = std::chrono::steady_clock::now();
    us_each[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  EXPECT_EQ(each.size(), 5u);
  std::sort(us_each.begin(), us_each.end());
  // How many (solid, object) pairs survive the bounds culling and reach GJK.
  const PandaGeometry g = body.geometry(q, 0.05);
  int pairs = 0;
  for (const int id : w.ids()) {
    const auto [lo, hi] = w.bounds(id);
    for (const Eigen::AlignedBox3d& b : g.solid_bounds)
      if ((lo - b.max()).cwiseMax(b.min() - hi).cwiseMax(0.0).norm() <= PandaQuery{}.max_distance)
        ++pairs;
  }
  const PandaDistance d = PandaBody::scene_distance(g, w);
  EXPECT_GT(pairs, 5);  // the scene does exercise GJK
  EXPECT_GT(d.distance, 0);
  EXPECT_LT(d.distance, 0.1);
  std::sort(us.begin(), us.end());
  std::printf(
      "arm vs table + 5 objects (geometry + query): median %.1f us, p90 %.1f us; %d solid-object "
      "pairs within the bounds margin; nearest: object %d, solid %d, %.4f m; per-object query: "
      "median %.1f us\n",
      us[n / 2], us[n * 9 / 10], pairs, d.object, d.solid, d.distance, us_each[n / 2]);
}

}  // namespace
}  // namespace nerp::sim
