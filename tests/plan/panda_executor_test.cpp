#include "plan/panda_executor.h"
#include "plan/panda_feasibility.h"
#include "plan/panda_plans.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "core/runtime.h"
#include "nn/collision_net.h"
#include "plan/episode.h"
#include "plan/frames.h"
#include "plan_test_util.h"
#include "sim/panda_body.h"

namespace nerp::plan {
namespace {

// Poses compared part by part (Isometry3d::isApprox trips a GCC 12 AVX-512 false warning).
bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() < 1e-9 &&
         (a.linear() - b.linear()).norm() < 1e-9;
}

PerceptionParams oracle_perception() {
  PerceptionParams pp;
  pp.segmentation.method = graph::SegmentationMethod::kOracle;
  pp.alignment = AlignmentMethod::kOracle;
  return pp;
}

// Objects on a table, seen by the test camera, segmented and aligned by the oracle: the
// executor gets only what a robot would see (the observed clouds).
struct Staged {
  sim::SceneSpec scene;
  sim::World world{sim::TableSpec{}};
  Perceived per;
  int node = -1;  // of object 0

  explicit Staged(sim::SceneSpec s)
      : scene(std::move(s)), world(sim::build_world(scene, scene.initial)) {
    const PerceptionParams pp = oracle_perception();
    const graph::ObservedCloud now =
        render_view(world, test::test_camera(), test::test_view(), nullptr);
    const graph::ObservedCloud target = render_view(
        sim::build_world(scene, scene.target), test::test_camera(), test::test_view(), nullptr);
    per = perceive(now, target, pp);
    for (int i = 0; i < per.num_nodes(); ++i)
      if (per.node_object[static_cast<std::size_t>(i)] == 0) node = i;
  }

  // Object 0's planned move: its observed target centroid minus its observed centroid.
  Decision decision() const {
    Decision d;
    d.node = node;
    d.object = 0;
    d.delta =
        (per.graph.nodes.block<1, 3>(node, 3) - per.graph.nodes.block<1, 3>(node, 0)).transpose();
    d.delta.z() = 0;
    return d;
  }
};

// A box to move and a cylinder beside its path, on the 0.8 x 0.6 table.
sim::SceneSpec box_and_neighbour(const sim::TableSpec& table = {}, double goal_x = 0.15,
                                 double box_size = 0.05) {
  sim::SceneSpec s;
  s.table = table;
  s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kBox, {box_size, box_size, 0.08},
                                     Eigen::Vector3f(0.85f, 0.15f, 0.1f)));
  s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kCylinder, {0.035, 0.1},
                                     Eigen::Vector3f(0.1f, 0.3f, 0.85f)));
  s.initial = {{-0.15, 0.05, 0.3}, {0.0, 0.1, 0.0}};
  s.target = {{goal_x, 0.0, 0.3}, {0.0, 0.1, 0.0}};
  return s;
}

ExecutionRequest request_for(const Staged& s, const Decision& d, Rng& rng) {
  ExecutionRequest r;
  r.world_id = 1;
  r.delta = d.delta;
  r.decision = &d;
  r.perceived = &s.per;
  r.node = s.node;
  r.rng = &rng;
  return r;
}

// Every recorded frame: the arm (and the held object) against the world as it was then. Objects
// other than the moved one stay put; the moved one is at its start before it is held, at its
// held pose while held, and at its final pose after.
void expect_no_contact(const PandaExecutor& ex, const sim::SceneSpec& scene,
                       const Eigen::Isometry3d& final_pose) {
  const std::vector<PandaFrame>& frames = ex.frames();
  ASSERT_FALSE(frames.empty());
  sim::World w = sim::build_world(scene, scene.initial);
  const sim::PandaKinematics kin(ex.robot());
  const sim::PandaBody body(kin);
  bool released = false;
  double closest = 1e9;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const PandaFrame& f = frames[i];
    if (f.held_world_id != 0) {
      w.set_pose(f.held_world_id, f.held_pose);
      released = true;  // from the next unheld frame on, the object is at its final pose
      EXPECT_TRUE(w.colliding_with(f.held_world_id).empty()) << "frame " << i;
    } else if (released) {
      w.set_pose(1, final_pose);
    }
    sim::PandaQuery q;
    q.include_base = false;
    q.exclude_id = f.held_world_id;
    const double d = sim::PandaBody::scene_distance(body.geometry(f.q, f.opening), w, q).distance;
    closest = std::min(closest, d);
    EXPECT_GE(d, -2e-4) << "frame " << i << " of " << frames.size();
  }
  std::printf("  %zu frames, closest arm-scene distance %.1f mm\n", frames.size(), closest * 1e3);
}

TEST(PandaExecutor, GraspsAndPlacesABoxAtTheGoal) {
  Staged s(box_and_neighbour());
  ASSERT_GE(s.node, 0);
  test::GeometricCollision net(0.01f);
  PandaExecutorParams p;
  p.record_frames = true;
  PandaExecutor ex(p, &net);
  Rng rng(3);
  const Decision d = s.decision();
  const auto t0 = std::chrono::steady_clock::now();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PandaStats& st = ex.stats();
  std::printf(
      "  execute %.2f s: %lld MPPI steps (%.1f steps/s in MPPI), %lld line steps, %lld "
      "net pairs\n",
      secs, static_cast<long long>(st.control_steps), st.control_steps / st.mppi_seconds,
      static_cast<long long>(st.line_steps), static_cast<long long>(st.net_pairs));
  ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
  EXPECT_EQ(r.mode, FailureMode::kNone);
  const Eigen::Vector3d at = s.world.pose(1).translation();
  const sim::PlanarPose& goal = s.scene.target[0];
  EXPECT_LT(std::hypot(at.x() - goal.x, at.y() - goal.y), 0.01) << at.transpose();
  EXPECT_TRUE(s.world.colliding_with(1).empty());
  EXPECT_TRUE(s.world.on_table(1));
  // The neighbour was not touched.
  EXPECT_LT((s.world.pose(2).translation() - s.scene.initial[1].isometry().translation()).norm(),
            1e-9);
  EXPECT_GT(st.control_steps, 0);
  // The arm ends above the table, clear of everything.
  EXPECT_GT(ex.frames().back().opening, 0.05);
  expect_no_contact(ex, s.scene, s.world.pose(1));
}

// The physical grasp (sim::World::grip): the box of the test above goes to its goal held by
// friction; with a grip too weak to hold its weight it slips out on the lift, a "drop", and the
// world is left valid (the box on the table, clear of the others).
TEST(PandaExecutor, PhysicalGraspCarriesTheBoxAndAWeakGripDropsIt) {
  for (const double force : {70.0, 0.5}) {
    SCOPED_TRACE("grip.force " + std::to_string(force));
    Staged s(box_and_neighbour());
    ASSERT_GE(s.node, 0);
    test::GeometricCollision net(0.01f);
    PandaExecutorParams p;
    p.physical_grasp = true;
    p.grip.force = force;
    p.record_frames = true;
    PandaExecutor ex(p, &net);
    Rng rng(3);
    const Decision d = s.decision();
    const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
    if (force < 1) {
      EXPECT_FALSE(r.ok);
      EXPECT_EQ(r.mode, FailureMode::kDrop) << r.failure;
      EXPECT_NE(r.failure.find("slipped"), std::string::npos) << r.failure;
    } else {
      ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
      // Closing fingers centre the box on the TCP, so the grasp's centring error (the partial
      // cloud's extent midpoint) adds to the planned move's: 1.5 cm, not the rigid hand's 1 cm.
      const Eigen::Vector3d at = s.world.pose(1).translation();
      const sim::PlanarPose& goal = s.scene.target[0];
      EXPECT_LT(std::hypot(at.x() - goal.x, at.y() - goal.y), 0.015) << at.transpose();
    }
    EXPECT_TRUE(s.world.colliding_with(1).empty());
    EXPECT_TRUE(s.world.on_table(1));
  }
}

TEST(PandaExecutor, GraspsABowlWiderThanTheGripperByItsRim) {
  // 10 cm across: no grasp across it fits the 8 cm stroke, one across its 5 mm wall does.
  sim::SceneSpec scene = box_and_neighbour();
  scene.shapes[0] = sim::make_shape(sim::ShapeFamily::kBowl, {0.05, 0.04, 0.005, 0.025},
                                    Eigen::Vector3f(0.85f, 0.15f, 0.1f));
  scene.initial[0] = {-0.15, 0.05, 0.0};
  scene.target[0] = {0.15, 0.0, 0.0};
  Staged s(scene);
  ASSERT_GE(s.node, 0);
  test::GeometricCollision net(0.01f);
  PandaExecutorParams p;
  p.record_frames = true;
  PandaExecutor ex(p, &net);
  Rng rng(3);
  const Decision d = s.decision();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
  const Eigen::Vector3d at = s.world.pose(1).translation();
  const sim::PlanarPose& goal = s.scene.target[0];
  EXPECT_LT(std::hypot(at.x() - goal.x, at.y() - goal.y), 0.01) << at.transpose();
  EXPECT_TRUE(s.world.colliding_with(1).empty());
  EXPECT_TRUE(s.world.on_table(1));
  expect_no_contact(ex, s.scene, s.world.pose(1));
  // Without rim grasps the same bowl cannot be picked up.
  Staged s2(scene);
  p.grasp.rim_grasps = false;
  PandaExecutor plain(p, &net);
  const ExecutionResult none = plain.execute(s2.world, request_for(s2, s2.decision(), rng));
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.mode, FailureMode::kNoGrasp) << none.failure;
}

TEST(PandaExecutor, PrefersTheCheapestReachablePlacementPoint) {
  Staged s(box_and_neighbour());
  ASSERT_GE(s.node, 0);
  PandaExecutor ex(PandaExecutorParams{}, nullptr);
  Rng rng(4);
  Decision d = s.decision();
  // Three points: unreachable (3 m away) but cheapest, then the goal, then a spot 5 cm off.
  const Vec3 c = s.per.graph.nodes.block<1, 3>(s.node, 0).transpose();
  const Vec3 goal = c + d.delta;
  d.placement_points.resize(3, 3);
  d.placement_points.row(0) = (goal + Vec3(3.0f, 0, 0)).transpose();
  d.placement_points.row(1) = goal.transpose();
  d.placement_points.row(2) = (goal + Vec3(0, -0.05f, 0)).transpose();
  d.placement_cost.resize(3);
  d.placement_cost << 0.0f, 0.001f, 0.05f;
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
  const Eigen::Vector3d at = s.world.pose(1).translation();
  EXPECT_LT(std::hypot(at.x() - s.scene.target[0].x, at.y() - s.scene.target[0].y), 0.01);
}

TEST(PandaExecutor, CarriesOverATallNeighbourAndBackAgain) {
  // An 18 cm tall wall between the start and the goal: the carried box must pass over it (the
  // u_xi double sees the clouds come close); then the same executor moves it back, starting
  // from where the first move left the arm.
  sim::SceneSpec scene = box_and_neighbour();
  scene.shapes[1] = sim::make_shape(sim::ShapeFamily::kBox, {0.04, 0.2, 0.18},
                                    Eigen::Vector3f(0.1f, 0.3f, 0.85f));
  scene.initial[1] = {0.0, 0.1, 0.0};
  scene.target[1] = scene.initial[1];
  Staged s(scene);
  ASSERT_GE(s.node, 0);
  // Clouds thinned to 256 points are ~1.5 cm apart: a 2 cm gap sees any overlap.
  test::GeometricCollision net(0.02f);
  PandaExecutorParams p;
  p.record_frames = true;
  PandaExecutor ex(p, &net);
  Rng rng(8);
  const Decision d = s.decision();
  const auto t0 = std::chrono::steady_clock::now();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PandaStats& st = ex.stats();
  std::printf(
      "  execute %.2f s: %lld MPPI steps (%.1f steps/s in MPPI), %lld net pairs in %d "
      "calls\n",
      secs, static_cast<long long>(st.control_steps), st.control_steps / st.mppi_seconds,
      static_cast<long long>(st.net_pairs), net.calls);
  ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
  const Eigen::Vector3d at = s.world.pose(1).translation();
  EXPECT_LT(std::hypot(at.x() - scene.target[0].x, at.y() - scene.target[0].y), 0.01);
  EXPECT_GT(ex.stats().net_pairs, 0);
  EXPECT_GT(net.calls, 0);
  expect_no_contact(ex, scene, s.world.pose(1));
  // The highest the held box's bottom got: over the wall's top.
  double highest = 0;
  for (const PandaFrame& f : ex.frames())
    if (f.held_world_id != 0) highest = std::max(highest, f.held_pose.translation().z());
  EXPECT_GT(highest, 0.18);

  // And back: re-perceive the moved scene and plan the reverse move.
  sim::SceneSpec back = scene;
  back.initial[0] = sim::PlanarPose::from_isometry(s.world.pose(1));
  back.target[0] = scene.initial[0];
  Staged s2(back);
  ASSERT_GE(s2.node, 0);
  const sim::PandaJoints q_end = ex.joints();
  const Decision d2 = s2.decision();
  s2.world.set_pose(1, s.world.pose(1));  // exactly where it came to rest
  const ExecutionResult r2 = ex.execute(s2.world, request_for(s2, d2, rng));
  ASSERT_TRUE(r2.ok) << r2.mode << ": " << r2.failure;
  EXPECT_TRUE(ex.frames().front().q.isApprox(q_end));  // started where the last move ended
  const Eigen::Vector3d home = s2.world.pose(1).translation();
  EXPECT_LT(std::hypot(home.x() - scene.initial[0].x, home.y() - scene.initial[0].y), 0.01);
  expect_no_contact(ex, back, s2.world.pose(1));
}

// Counts what reaches a collision model.
class CountingModel : public PairCollisionModel {
 public:
  explicit CountingModel(const PairCollisionModel& inner) : inner_(inner) {}
  std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng& rng) const override {
    calls += 1;
    pairs_scored += static_cast<std::int64_t>(pairs.size());
    largest = std::max(largest, static_cast<int>(pairs.size()));
    for (const CloudPair& p : pairs) most_points = std::max(most_points, p.moved.rows());
    return inner_.probabilities(pairs, rng);
  }
  int input_points() const override { return inner_.input_points(); }
  mutable int calls = 0, largest = 0;
  mutable std::int64_t pairs_scored = 0;
  mutable Index most_points = 0;

 private:
  const PairCollisionModel& inner_;
};

TEST(PandaExecutor, NetInTheLoopIsBudgetedPerIteration) {
  // The full-size u_xi architecture (untrained: its answers are arbitrary, its cost is real) on
  // the wall scene with a tight pair budget: no call may exceed it, and the stats count every
  // pair the model saw. Prints the control rate with the net in the loop (the arm's own checks
  // still avoid the wall; the held box may touch it: any outcome but an invalid world passes).
  sim::SceneSpec scene = box_and_neighbour();
  scene.shapes[1] = sim::make_shape(sim::ShapeFamily::kBox, {0.04, 0.2, 0.18},
                                    Eigen::Vector3f(0.1f, 0.3f, 0.85f));
  scene.initial[1] = {0.0, 0.1, 0.0};
  scene.target[1] = scene.initial[1];
  Staged s(scene);
  ASSERT_GE(s.node, 0);
  configure_runtime(1);  // as `nerp plan` does: one GEMM thread (two spin on a shared VM)
  Rng init(0);
  nn::CollisionNet<float> cnet(nn::CollisionNetConfig{}, init);
  cnet.eval();
  const CollisionNetPairModel u_xi(cnet, 128);
  CountingModel counting(u_xi);
  PandaExecutorParams p;
  p.max_net_pairs = 48;
  p.collision_threshold = 1;  // untrained answers would block everything; the net still runs
  p.cloud_points = 0;         // the model's 128
  p.max_control_steps = 60;
  PandaExecutor ex(p, &counting);
  Rng rng(11);
  const Decision d = s.decision();
  const auto t0 = std::chrono::steady_clock::now();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const PandaStats& st = ex.stats();
  std::printf(
      "  %s %s: %.2f s, %lld MPPI steps, %.1f steps/s in MPPI, %lld net pairs in %d "
      "calls (largest %d)\n",
      r.ok ? "ok" : to_string(r.mode).c_str(), r.failure.c_str(), secs,
      static_cast<long long>(st.control_steps), st.control_steps / st.mppi_seconds,
      static_cast<long long>(st.net_pairs), counting.calls, counting.largest);
  EXPECT_GT(counting.calls, 0);
  EXPECT_LE(counting.largest, p.max_net_pairs);
  EXPECT_EQ(st.net_pairs, counting.pairs_scored);
  EXPECT_LE(counting.most_points, 128);
  for (const int id : s.world.ids()) EXPECT_TRUE(s.world.colliding_with(id).empty()) << id;
}

TEST(PandaExecutor, HiddenObstacleAtThePlaceIsACollisionAndLeavesTheWorldValid) {
  // An object the camera never saw stands at the goal: lowering the box into it is a collision,
  // the box drops from its last free pose and, resting on it, is put back.
  Staged s(box_and_neighbour());
  ASSERT_GE(s.node, 0);
  const Eigen::Isometry3d before = s.world.pose(1);
  const int hidden =
      s.world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.06, 0.06, 0.04}), s.scene.target[0]);
  PandaExecutor ex(PandaExecutorParams{}, nullptr);
  Rng rng(9);
  const Decision d = s.decision();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.mode, FailureMode::kCollision) << r.failure;
  EXPECT_NE(r.failure.find("object " + std::to_string(hidden - 1)), std::string::npos) << r.failure;
  for (const int id : s.world.ids()) EXPECT_TRUE(s.world.colliding_with(id).empty()) << id;
  EXPECT_TRUE(s.world.on_table(1));
  // Either back at the start, or dropped beside the obstacle on the table.
  const bool restored = same_pose(s.world.pose(1), before);
  EXPECT_TRUE(restored || s.world.bounds(1).first.z() < 0.005) << r.failure;
}

// guarded_place: a 3 mm mat the camera never saw lies under the goal. Lowering the box onto it
// is a collision (the object drops) without the guard; with it the descent stops at the
// contact, the box is released there and rests on the mat at its goal, and the arm backs out.
TEST(PandaExecutor, AGuardedPlaceReleasesAtTheFirstContact) {
  for (const bool guarded : {false, true}) {
    SCOPED_TRACE(guarded ? "guarded" : "unguarded");
    Staged s(box_and_neighbour());
    ASSERT_GE(s.node, 0);
    const int mat = s.world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.12, 0.12, 0.003}),
                                s.scene.target[0]);
    PandaExecutorParams p;
    p.guarded_place = guarded;
    p.record_frames = true;
    PandaExecutor ex(p, nullptr);
    Rng rng(9);
    const Decision d = s.decision();
    const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
    for (const int id : s.world.ids()) EXPECT_TRUE(s.world.colliding_with(id).empty()) << id;
    if (!guarded) {
      EXPECT_EQ(r.mode, FailureMode::kCollision) << r.failure;
      EXPECT_EQ(ex.stats().guarded_releases, 0);
      EXPECT_NE(r.failure.find("lowering: the held object hit object " + std::to_string(mat - 1)),
                std::string::npos)
          << r.failure;
      continue;
    }
    ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
    EXPECT_EQ(ex.stats().guarded_releases, 1);
    const Eigen::Vector3d at = s.world.pose(1).translation();
    const sim::PlanarPose& goal = s.scene.target[0];
    EXPECT_LT(std::hypot(at.x() - goal.x, at.y() - goal.y), 0.01) << at.transpose();
    EXPECT_NEAR(s.world.bounds(1).first.z(), 0.003, 0.002);
    // The retreat starts where the descent stopped: the last frames rise, the hand open.
    const sim::PandaKinematics kin(ex.robot());
    const std::vector<PandaFrame>& f = ex.frames();
    ASSERT_GE(f.size(), 2u);
    EXPECT_EQ(f.back().held_world_id, 0);
    EXPECT_GT(kin.tcp(f.back().q).translation().z(), kin.tcp(f[f.size() - 2].q).translation().z());
  }
}

TEST(PandaExecutor, TooFewControlStepsIsATimeoutWithTheWorldUnchanged) {
  Staged s(box_and_neighbour());
  ASSERT_GE(s.node, 0);
  PandaExecutorParams p;
  p.max_control_steps = 2;  // the approach to the pre-grasp alone needs more
  PandaExecutor ex(p, nullptr);
  Rng rng(10);
  std::vector<Eigen::Isometry3d> before;
  for (const int id : s.world.ids()) before.push_back(s.world.pose(id));
  const Decision d = s.decision();
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.mode, FailureMode::kTimeout) << r.failure;
  EXPECT_EQ(ex.stats().control_steps, 2);
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_TRUE(same_pose(s.world.pose(s.world.ids()[i]), before[i])) << "object " << i;
}

TEST(PandaExecutor, TooWideAnObjectIsNoGrasp) {
  Staged s(box_and_neighbour({}, 0.15, 0.12));  // 12 x 12 cm: wider than the 8 cm stroke
  ASSERT_GE(s.node, 0);
  PandaExecutor ex(PandaExecutorParams{}, nullptr);
  Rng rng(5);
  const Decision d = s.decision();
  const Eigen::Isometry3d before = s.world.pose(1);
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.mode, FailureMode::kNoGrasp) << r.failure;
  EXPECT_NE(r.failure.find("exceeds"), std::string::npos) << r.failure;
  EXPECT_TRUE(same_pose(s.world.pose(1), before));
}

// Moves perceived object 0 to its observed goal, every decision (perception-based, like NeRP).
class ScriptedMove : public Policy {
 public:
  std::string name() const override { return "scripted"; }
  Decision decide(const DecisionContext& ctx, Rng&) override {
    horizons.push_back(ctx.horizon_left);
    Decision d;
    for (int i = 0; i < ctx.perceived->num_nodes(); ++i)
      if (ctx.perceived->node_object[static_cast<std::size_t>(i)] == 0) d.node = i;
    if (d.node < 0) {
      d.stop = true;
      return d;
    }
    const auto& n = ctx.perceived->graph.nodes;
    d.delta = (n.block<1, 3>(d.node, 3) - n.block<1, 3>(d.node, 0)).transpose();
    d.delta.z() = 0;
    return d;
  }
  std::vector<int> horizons;
};

TEST(PandaExecutor, NoGraspGivesTheHorizonBackInAnEpisode) {
  const sim::SceneSpec scene = box_and_neighbour({}, 0.15, 0.12);
  ScriptedMove policy;
  PandaExecutor ex(PandaExecutorParams{}, nullptr);
  EpisodeParams ep;
  ep.view = test::test_view();
  ep.perception.segmentation.method = graph::SegmentationMethod::kOracle;
  ep.perception.alignment = AlignmentMethod::kOracle;
  ep.max_failed_executions = 3;
  Rng rng(6);
  const EpisodeResult r = run_episode(scene, test::test_camera(), policy, ex, ep, rng);
  EXPECT_EQ(r.actions, 3);
  EXPECT_EQ(r.failed_executions, 3);
  EXPECT_EQ(r.failure_modes.at(FailureMode::kNoGrasp), 3);
  EXPECT_EQ(r.end_reason, EndReason::kFailedExecutions);
  EXPECT_EQ(policy.horizons, (std::vector<int>{4, 4, 4}));  // 2k, never spent
}

TEST(PandaExecutor, UnreachablePlacementIsNoIkAndChangesNothing) {
  // A 3 m table: the robot stands at the middle of its long side, the goal 1.3 m to the right.
  const sim::TableSpec table{3.0, 0.6, 0.04};
  Staged s(box_and_neighbour(table));
  ASSERT_GE(s.node, 0);
  PandaExecutor ex(PandaExecutorParams{}, nullptr);
  const sim::PandaJoints q0 = ex.joints();
  Rng rng(7);
  Decision d = s.decision();
  d.delta.x() += 1.15f;  // the camera does not see that far: the planned move goes there
  std::vector<Eigen::Isometry3d> before;
  for (const int id : s.world.ids()) before.push_back(s.world.pose(id));
  const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.mode, FailureMode::kNoIk) << r.failure;
  EXPECT_NE(r.failure.find("placement"), std::string::npos) << r.failure;
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_TRUE(same_pose(s.world.pose(s.world.ids()[i]), before[i])) << "object " << i;
  EXPECT_TRUE(ex.joints().isApprox(q0));
  EXPECT_LT(ex.robot().base.translation().y(), -table.half_y());
}

// A 4 x 6 cm box, taken across its 4 cm (the 6 cm with the fingers is wider than the stroke), to
// go between two posts 7 cm apart along x: at the pick's yaw the 2 cm fingers would come down
// onto the posts, turned by a quarter turn they stand clear in y and the box's 6 cm fits
// between them. Kept at the pick's yaw the move has no placement (no ik); allowed to turn, the
// box goes down turned, at its goal.
sim::SceneSpec box_between_posts() {
  sim::SceneSpec s;
  s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kBox, {0.035, 0.05, 0.08},
                                     Eigen::Vector3f(0.85f, 0.15f, 0.1f)));
  for (int k = 0; k < 2; ++k)
    s.shapes.push_back(sim::make_shape(sim::ShapeFamily::kBox, {0.03, 0.03, 0.075},
                                       Eigen::Vector3f(0.1f, 0.3f, 0.85f)));
  const double post = 0.04 + 0.015;  // the posts' near faces 3.5 cm from the goal
  s.initial = {{-0.15, 0.05, 0.0}, {0.15 - post, -0.05, 0.0}, {0.15 + post, -0.05, 0.0}};
  s.target = s.initial;
  s.target[0] = {0.15, -0.05, 0.0};
  return s;
}

TEST(PandaExecutor, TurnsTheHeldObjectWhereItsFingersWouldLandOnANeighbour) {
  for (const bool turn : {false, true}) {
    SCOPED_TRACE(turn ? "place_yaws_deg [0, 90]" : "place_yaws_deg [0]");
    Staged s(box_between_posts());
    ASSERT_GE(s.node, 0);
    PandaExecutorParams p;
    if (turn) p.place_yaws = {0.0, std::numbers::pi / 2};
    test::GeometricCollision net(0.005f);
    PandaExecutor ex(p, &net);
    Rng rng(5);
    const Decision d = s.decision();
    const Eigen::Isometry3d before = s.world.pose(1);
    const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
    if (!turn) {
      EXPECT_EQ(r.mode, FailureMode::kNoIk) << r.failure;
      EXPECT_NE(r.failure.find("without a straight segment"), std::string::npos) << r.failure;
      EXPECT_TRUE(same_pose(s.world.pose(1), before));
      continue;
    }
    ASSERT_TRUE(r.ok) << r.mode << ": " << r.failure;
    const Eigen::Vector3d at = s.world.pose(1).translation();
    const sim::PlanarPose& goal = s.scene.target[0];
    EXPECT_LT(std::hypot(at.x() - goal.x, at.y() - goal.y), 0.01) << at.transpose();
    // A quarter turn (a box's quarter turn looks the same, so only its frame tells).
    const Eigen::Vector3d x_axis = s.world.pose(1).linear().col(0);
    EXPECT_LT(std::abs(x_axis.x()), 0.1) << x_axis.transpose();
    EXPECT_TRUE(s.world.colliding_with(1).empty());
    for (int id = 2; id <= 3; ++id)
      EXPECT_LT((s.world.pose(id).translation() -
                 s.scene.initial[static_cast<std::size_t>(id - 1)].isometry().translation())
                    .norm(),
                1e-9)
          << "post " << id;
  }
}

// undo_turns: the executor remembers the turn it gave an object at a place and, at that object's
// next place, tries first the yaw that turns it back. A box is put down turned by +20 degrees
// (the first of the listed yaws that tie at no turn so far), then moved on: without undo_turns
// the listed order turns it by +20 again (+40 in all), with it the second place turns it back.
TEST(PandaExecutor, UndoTurnsTurnsAnObjectBackAtItsNextPlace) {
  const double deg20 = 20 * std::numbers::pi / 180;
  // The arm's last waypoints reach the place pose to IK's tolerance (a few microradians here).
  constexpr double kYawTolerance = 1e-4;
  EXPECT_EQ(panda::undo_first({0.0, deg20, -deg20}, 0.0),
            (std::vector<double>{0.0, deg20, -deg20}));
  EXPECT_EQ(panda::undo_first({0.0, deg20, -deg20, 2 * deg20, -2 * deg20}, deg20),
            (std::vector<double>{-deg20, 0.0, -2 * deg20, deg20, 2 * deg20}));
  for (const bool undo : {false, true}) {
    SCOPED_TRACE(undo ? "undo_turns" : "listed order");
    Staged s(box_and_neighbour(sim::TableSpec{}, 0.15, 0.045));
    ASSERT_GE(s.node, 0);
    PandaExecutorParams p;
    p.place_yaws = {deg20, -deg20};
    p.undo_turns = undo;
    test::GeometricCollision net(0.01f);
    PandaExecutor ex(p, &net);
    Rng rng(7);
    const double yaw0 = sim::PlanarPose::from_isometry(s.world.pose(1)).yaw;
    const Decision first = s.decision();
    const ExecutionResult r1 = ex.execute(s.world, request_for(s, first, rng));
    ASSERT_TRUE(r1.ok) << r1.mode << ": " << r1.failure;
    EXPECT_NEAR(sim::wrap_angle(sim::PlanarPose::from_isometry(s.world.pose(1)).yaw - yaw0), deg20,
                kYawTolerance);
    Staged again(s.scene);  // the same scene, seen again where the first move left the box
    again.world = std::move(s.world);
    again.per = perceive(render_view(again.world, test::test_camera(), test::test_view(), nullptr),
                         render_view(sim::build_world(again.scene, again.scene.target),
                                     test::test_camera(), test::test_view(), nullptr),
                         oracle_perception());
    Decision second = again.decision();
    second.delta = Vec3(0, -0.1f, 0);
    const ExecutionResult r2 = ex.execute(again.world, request_for(again, second, rng));
    ASSERT_TRUE(r2.ok) << r2.mode << ": " << r2.failure;
    EXPECT_NEAR(sim::wrap_angle(sim::PlanarPose::from_isometry(again.world.pose(1)).yaw - yaw0),
                undo ? 0.0 : 2 * deg20, kYawTolerance);
    EXPECT_TRUE(again.world.colliding_with(1).empty());
  }
}

// Robot-aware planning's view of the same cases (plan/panda_feasibility.h): it agrees with what
// the executor then does. The box the executor grasps and places is graspable and its planned
// move feasible (not with the neighbour imagined at the goal); the 12 cm box it cannot grasp is
// not graspable; the placement 1.3 m away that it finds without IK is infeasible, and so is a
// pick from there.
TEST(PandaFeasibility, AgreesWithTheExecutorOnGraspsAndReach) {
  {
    Staged s(box_and_neighbour());
    ASSERT_GE(s.node, 0);
    PandaExecutor ex(PandaExecutorParams{}, nullptr);
    MoveFeasibility* f = ex.feasibility();
    ASSERT_NE(f, nullptr);
    f->prepare(s.per, s.world.table());
    EXPECT_TRUE(f->graspable(s.node));
    const Vec3 delta = s.decision().delta;
    const Mat still = Mat::Zero(s.per.num_nodes(), 3);
    EXPECT_TRUE(f->feasible(s.node, delta, still));
    // The neighbour imagined where the box goes: the hand cannot come down there.
    const int other = 1 - s.node;
    Mat crowded = still;
    crowded.row(other) = (s.per.graph.nodes.block<1, 3>(s.node, 0) + delta.transpose() -
                          s.per.graph.nodes.block<1, 3>(other, 0));
    crowded(other, 2) = 0;
    EXPECT_FALSE(f->feasible(s.node, delta, crowded));
    Rng rng(5);
    const Decision d = s.decision();
    EXPECT_TRUE(ex.execute(s.world, request_for(s, d, rng)).ok);
  }
  {
    Staged s(box_and_neighbour({}, 0.15, 0.12));
    PandaExecutor ex(PandaExecutorParams{}, nullptr);
    ex.feasibility()->prepare(s.per, s.world.table());
    EXPECT_FALSE(ex.feasibility()->graspable(s.node));
    EXPECT_FALSE(
        ex.feasibility()->feasible(s.node, s.decision().delta, Mat::Zero(s.per.num_nodes(), 3)));
  }
  {
    const sim::TableSpec table{3.0, 0.6, 0.04};
    Staged s(box_and_neighbour(table));
    PandaExecutor ex(PandaExecutorParams{}, nullptr);
    auto* f = dynamic_cast<PandaFeasibility*>(ex.feasibility());
    ASSERT_NE(f, nullptr);
    f->prepare(s.per, table);
    Vec3 far = s.decision().delta;
    far.x() += 1.15f;
    EXPECT_TRUE(f->graspable(s.node));
    const Mat still = Mat::Zero(s.per.num_nodes(), 3);
    Mat moved = still;  // the node itself imagined far away: picked there
    moved.row(s.node) = far.transpose();
    EXPECT_TRUE(f->feasible(s.node, s.decision().delta, still));
    EXPECT_FALSE(f->feasible(s.node, far, still));
    EXPECT_FALSE(f->feasible(s.node, s.decision().delta, moved));
    // Asked again, the answers come from the cache: no new IK solves.
    const std::int64_t solves = f->ik_solves();
    EXPECT_FALSE(f->feasible(s.node, far, still));
    EXPECT_EQ(f->ik_solves(), solves);
  }
}

// With the table estimated from the view, the planner plans in another frame (here turned by pi
// and moved: an estimate whose x came out the other way) on a table of other sides, whose longer
// side is not the true one's. The robot still stands where the executor puts it for the
// simulator's table: locate_robot gives the answers of the world's frame, and without it the
// robot would be imagined beside the estimated table's long edge, in the planner's frame.
TEST(PandaFeasibility, JudgesMovesWhereTheRobotStandsWhenThePlannerFrameIsNotTheWorlds) {
  const sim::TableSpec table{3.0, 0.6, 0.04};  // the base at (0, -0.5), facing +y
  Staged s(box_and_neighbour(table));
  ASSERT_GE(s.node, 0);
  const Mat still = Mat::Zero(s.per.num_nodes(), 3);
  const Eigen::Isometry3d planner_from_world =
      Eigen::Translation3d(0.04, -0.03, 0) *
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
  const Perceived seen = transformed(s.per, planner_from_world);
  const sim::TableSpec estimated{0.62, 0.6, 0.04};
  const auto turned = [&](const Vec3& v) {
    return Vec3((planner_from_world.linear() * v.cast<double>()).cast<float>());
  };
  const Vec3 near = s.decision().delta;
  std::vector<Vec3> moves = {near};
  for (double x = -0.6; x <= 0.61; x += 0.3)
    for (double y = -0.3; y <= 0.61; y += 0.3) moves.push_back(Vec3(float(x), float(y), 0));
  PandaExecutor world_ex(PandaExecutorParams{}, nullptr),
      located_ex(PandaExecutorParams{}, nullptr), unlocated_ex(PandaExecutorParams{}, nullptr);
  MoveFeasibility* in_world = world_ex.feasibility();
  in_world->prepare(s.per, table);
  MoveFeasibility* located = located_ex.feasibility();
  located->locate_robot(table, planner_from_world);
  located->prepare(seen, estimated);
  MoveFeasibility* unlocated = unlocated_ex.feasibility();
  unlocated->prepare(seen, estimated);
  EXPECT_TRUE(located->graspable(s.node));
  // The IK cache's cells lie elsewhere in the other frame, so a pose at the edge of what the arm
  // can do may fall either way: one of the 21 does (the box put down 0.29 m from the base).
  std::size_t agree = 0, agree_unlocated = 0;
  for (const Vec3& m : moves) {
    const bool w = in_world->feasible(s.node, m, still);
    agree += w == located->feasible(s.node, turned(m), still);
    agree_unlocated += w == unlocated->feasible(s.node, turned(m), still);
  }
  EXPECT_TRUE(in_world->feasible(s.node, near, still));
  EXPECT_TRUE(located->feasible(s.node, turned(near), still));
  EXPECT_GE(agree, moves.size() - 1);
  EXPECT_LE(agree_unlocated, moves.size() - 8);  // 10 of 21 agree
}

TEST(PandaExecutor, BaseStandsBesideTheLongEdge) {
  PandaExecutorParams p;
  const sim::PandaConfig wide = p.robot_for(sim::TableSpec{0.9, 0.5, 0.04});
  EXPECT_NEAR(wide.base.translation().y(), -0.25 - p.base_offset, 1e-12);
  EXPECT_NEAR(wide.base.translation().x(), 0, 1e-12);
  // Facing +y: the base's x axis points across the table.
  EXPECT_GT(wide.base.linear().col(0).y(), 0.999);
  const sim::PandaConfig deep = p.robot_for(sim::TableSpec{0.5, 0.7, 0.04});
  EXPECT_NEAR(deep.base.translation().x(), -0.25 - p.base_offset, 1e-12);
  EXPECT_GT(deep.base.linear().col(0).x(), 0.999);
  p.base_beside_table = false;
  EXPECT_TRUE(same_pose(p.robot_for(sim::TableSpec{}).base, p.robot.base));
}

// The camera sees part of an object: here the far 8 mm of a 5 cm wide box are missing from its
// cloud, so the grasp's width is short and the far finger comes down 2-3 mm inside the box.
// Strict contact rules make that "no ik" (the 10 cm side rules out every other axis);
// grasp_contact_depth lets the hand nudge it, as a real one would.
TEST(PandaExecutor, ShortCloudWidthIsToleratedUpToGraspContactDepth) {
  sim::SceneSpec scene = box_and_neighbour();
  scene.shapes[0] = sim::make_shape(sim::ShapeFamily::kBox, {0.05, 0.1, 0.08},
                                    Eigen::Vector3f(0.85f, 0.15f, 0.1f));
  scene.initial[0].yaw = 0;
  scene.target[0].yaw = 0;
  scene.initial[1].y = scene.target[1].y = 0.22;  // the neighbour out of the way
  const auto run = [&](double depth) {
    Staged s(scene);
    EXPECT_GE(s.node, 0);
    Mat& cloud = s.per.clouds[static_cast<std::size_t>(s.node)];
    const double far_x = scene.initial[0].x + 0.025 - 0.008;
    std::vector<Index> keep;
    for (Index i = 0; i < cloud.rows(); ++i)
      if (cloud(i, 0) < far_x) keep.push_back(i);
    cloud = Mat(cloud(keep, Eigen::all));
    PandaExecutorParams p;
    p.grasp.margin = 0.005;  // as configs/plan/nerp.yaml
    p.grasp_contact_depth = depth;
    test::GeometricCollision net(0.01f);
    PandaExecutor ex(p, &net);
    Rng rng(7);
    const Decision d = s.decision();
    const ExecutionResult r = ex.execute(s.world, request_for(s, d, rng));
    const Eigen::Vector3d at = s.world.pose(1).translation();
    const double err = std::hypot(at.x() - scene.target[0].x, at.y() - scene.target[0].y);
    return std::make_pair(r, err);
  };
  const ExecutionResult strict = run(0.0).first;
  EXPECT_FALSE(strict.ok);
  EXPECT_EQ(strict.mode, FailureMode::kNoIk) << strict.failure;
  const auto [tolerant, err] = run(0.005);
  ASSERT_TRUE(tolerant.ok) << tolerant.mode << ": " << tolerant.failure;
  EXPECT_LT(err, 0.01);
}

TEST(PandaExecutor, RimGraspConfigKeys) {
  const Config c = Config::parse(
      "grasp: {rim_grasps: false, rim_band: 0.008, max_rim_width: 0.015, rim_grip_depth: 0.01, "
      "num_rim_rays: 16, rim_penalty: 2, below_widest: true}\n",
      "panda.yaml");
  const PandaExecutorParams p = PandaExecutorParams::from_config(c);
  c.check_unknown_keys();
  EXPECT_FALSE(p.grasp.rim_grasps);
  EXPECT_DOUBLE_EQ(p.grasp.rim_band, 0.008);
  EXPECT_DOUBLE_EQ(p.grasp.max_rim_width, 0.015);
  EXPECT_DOUBLE_EQ(p.grasp.rim_grip_depth, 0.01);
  EXPECT_EQ(p.grasp.num_rim_rays, 16);
  EXPECT_DOUBLE_EQ(p.grasp.rim_penalty, 2);
  EXPECT_TRUE(p.grasp.below_widest);
}

TEST(PandaExecutor, ConfigKeys) {
  const Config c = Config::parse(
      "approach_height: 0.12\nguarded_place: true\nundo_turns: true\ngrasp_contact_depth: "
      "0.002\nmax_control_steps: "
      "50\nrobot: {base_x: "
      "0.1, base_y: -0.5, "
      "base_yaw_deg: 90}\nik: {max_restarts: 5}\ngrasp: {margin: 0.008, min_margin: 0.003, "
      "num_yaws: 4}\n"
      "mppi: {samples: 32, horizon: 10}\n",
      "panda.yaml");
  const PandaExecutorParams p = PandaExecutorParams::from_config(c);
  c.check_unknown_keys();
  EXPECT_DOUBLE_EQ(p.approach_height, 0.12);
  EXPECT_TRUE(p.guarded_place);
  EXPECT_FALSE(PandaExecutorParams{}.guarded_place);
  EXPECT_TRUE(p.undo_turns);
  EXPECT_FALSE(PandaExecutorParams{}.undo_turns);
  EXPECT_DOUBLE_EQ(p.grasp_contact_depth, 0.002);
  EXPECT_EQ(p.max_control_steps, 50);
  EXPECT_FALSE(p.base_beside_table);
  EXPECT_NEAR(p.robot.base.translation().y(), -0.5, 1e-12);
  EXPECT_NEAR(p.robot.base.linear().col(0).y(), 1, 1e-12);
  EXPECT_EQ(p.ik.max_restarts, 5);
  EXPECT_DOUBLE_EQ(p.grasp.margin, 0.008);
  EXPECT_DOUBLE_EQ(p.grasp.min_margin, 0.003);
  EXPECT_EQ(p.grasp.num_yaws, 4);
  EXPECT_EQ(p.mppi.samples, 32);
  EXPECT_EQ(p.mppi.horizon, 10);
  EXPECT_TRUE(PandaExecutorParams::from_config(Config()).base_beside_table);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"approach_heigth: 0.1\n", "approach_heigth"},
      {"grasp: {marginn: 0.01}\n", "grasp.marginn"},
      {"robot: {base_z: 0.1}\n", "robot.base_z"},
      {"mppi: {sampels: 8}\n", "mppi.sampels"}};
  for (const auto& [yaml, key] : bad) {
    const Config b = Config::parse(yaml, "panda.yaml");
    PandaExecutorParams::from_config(b);
    try {
      b.check_unknown_keys();
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("panda.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
    }
  }
  EXPECT_THROW(PandaExecutorParams::from_config(Config::parse("lift_height: -1\n", "p.yaml")),
               Error);
  EXPECT_THROW(
      PandaExecutorParams::from_config(Config::parse("grasp: {min_margin: -0.001}\n", "p.yaml")),
      Error);
}

TEST(PandaExecutor, PlaceYawsAreDegreesInOrder) {
  EXPECT_EQ(PandaExecutorParams::from_config(Config()).place_yaws, std::vector<double>{0.0});
  const PandaExecutorParams physical = PandaExecutorParams::from_config(
      Config::parse("physical_grasp: true\ngrip: {force: 20, friction: 0.5}\n", "p.yaml"));
  EXPECT_TRUE(physical.physical_grasp);
  EXPECT_DOUBLE_EQ(physical.grip.force, 20);
  EXPECT_DOUBLE_EQ(physical.grip.friction, 0.5);
  try {
    PandaExecutorParams::from_config(Config::parse("grip: {friction: -1}\n", "p.yaml"));
    ADD_FAILURE() << "no error for a negative friction";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.yaml: grip.friction"), std::string::npos) << e.what();
  }
  const PandaExecutorParams p =
      PandaExecutorParams::from_config(Config::parse("place_yaws_deg: [0, 45, -90]\n", "p.yaml"));
  ASSERT_EQ(p.place_yaws.size(), 3u);
  EXPECT_DOUBLE_EQ(p.place_yaws[1], std::numbers::pi / 4);
  EXPECT_DOUBLE_EQ(p.place_yaws[2], -std::numbers::pi / 2);
  for (const std::string yaml : {"place_yaws_deg: []\n", "place_yaws_deg: [0, 200]\n"}) {
    try {
      PandaExecutorParams::from_config(Config::parse(yaml, "p.yaml"));
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("p.yaml: place_yaws_deg"), std::string::npos)
          << e.what();
    }
  }
  PandaExecutorParams q;
  q.place_yaws.clear();
  EXPECT_THROW(q.validate(), Error);
}

// The ik and grasp subsections are read by their structs' own readers, whose ranges are their
// validate()'s: a value a file may not give, code may not give either (and the other way).
TEST(PandaExecutor, SubsectionRangesAreTheStructsOwn) {
  auto error_in = [](const std::string& yaml) {
    try {
      PandaExecutorParams::from_config(Config::parse(yaml, "panda.yaml"));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"ik: {damping_bias: 0}\n", "ik.damping_bias"},
           {"ik: {max_iterations: 0}\n", "ik.max_iterations"},
           {"grasp: {num_offsets: 51}\n", "grasp.num_offsets"},
           {"grasp: {max_opening: 0.09}\n", "grasp.max_opening"}}) {
    const std::string what = error_in(yaml);
    EXPECT_NE(what.find("panda.yaml: " + key), std::string::npos) << yaml << ": " << what;
  }
  EXPECT_EQ(error_in("ik: {damping_bias: 1}\ngrasp: {num_offsets: 50}\n"), "");
  sim::IkOptions ik;
  ik.damping_bias = 0;
  EXPECT_THROW(ik.validate(), Error);
  GraspParams g;
  g.num_offsets = 51;
  EXPECT_THROW(g.validate(), Error);
}

// The executor's own fields: one range table serves the reader and validate(), so the value a
// file is refused for is refused from code too, under the same key, and the bounds are accepted.
TEST(PandaExecutor, ValidateSharesTheReadersRanges) {
  EXPECT_NO_THROW(PandaExecutorParams().validate());
  auto code_error = [](auto set) {
    PandaExecutorParams p;
    set(p);
    try {
      p.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(code_error([](auto& p) { p.lift_height = -1; }).find("panda.lift_height"),
            std::string::npos);
  EXPECT_NE(code_error([](auto& p) { p.max_control_steps = 0; }).find("panda.max_control_steps"),
            std::string::npos);
  EXPECT_NE(code_error([](auto& p) {
              p.collision_threshold = std::nan("");
            }).find("panda.collision_threshold: expected a value in [0, 1], got nan"),
            std::string::npos);
  EXPECT_NE(code_error([](auto& p) { p.ik.damping_bias = 0; }).find("panda.ik.damping_bias"),
            std::string::npos);
  EXPECT_NE(code_error([](auto& p) { p.base_offset = 3; }).find("panda.robot.base_offset"),
            std::string::npos);
  EXPECT_EQ(code_error([](auto& p) { p.max_control_steps = 100000; }), "");
  EXPECT_THROW(
      PandaExecutorParams::from_config(Config::parse("max_control_steps: 100001\n", "p.yaml")),
      Error);
  EXPECT_EQ(PandaExecutorParams::from_config(Config::parse("max_control_steps: 100000\n", "p.yaml"))
                .max_control_steps,
            100000);
  PandaExecutorParams bad;
  bad.line_step = 0;
  EXPECT_THROW(PandaExecutor(bad, nullptr), Error);
}

}  // namespace
}  // namespace nerp::plan
