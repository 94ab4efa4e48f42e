#include "plan/episode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "plan/nerp_planner.h"
#include "plan/teleport_executor.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

// Knows the truth (like the expert): moves the first object not at its goal straight there.
class StraightToGoal : public Policy {
 public:
  std::string name() const override { return "straight"; }
  bool uses_perception() const override { return false; }
  Decision decide(const DecisionContext& ctx, Rng&) override {
    horizons.push_back(ctx.horizon_left);
    Decision d;
    for (int k = 0; k < ctx.scene->size(); ++k) {
      const Eigen::Vector3d at = ctx.world->pose((*ctx.world_ids)[k]).translation();
      const sim::PlanarPose& goal = ctx.scene->target[static_cast<std::size_t>(k)];
      const Vec3 delta(static_cast<float>(goal.x - at.x()), static_cast<float>(goal.y - at.y()), 0);
      if (delta.norm() > 1e-3f) {
        d.object = k;
        d.delta = delta;
        return d;
      }
    }
    d.stop = true;
    return d;
  }
  std::vector<int> horizons;
};

class AlwaysFails : public Executor {
 public:
  std::string name() const override { return "fails"; }
  ExecutionResult execute(sim::World&, const ExecutionRequest&) override {
    ++calls;
    return {false, "dropped it", FailureMode::kCollision};
  }
  int calls = 0;
};

// Succeeds (without moving anything) on odd calls, fails on even ones.
class Flaky : public Executor {
 public:
  std::string name() const override { return "flaky"; }
  ExecutionResult execute(sim::World&, const ExecutionRequest&) override {
    ++calls;
    return calls % 2 == 1 ? ExecutionResult{true, "", FailureMode::kNone}
                          : ExecutionResult{false, "slipped", FailureMode::kCollision};
  }
  int calls = 0;
};

// Never finds a move (every proposal rejected): node -1, no stop.
class NoMove : public Policy {
 public:
  std::string name() const override { return "no-move"; }
  bool uses_perception() const override { return false; }
  Decision decide(const DecisionContext&, Rng&) override {
    Decision d;
    d.reason = "every proposal rejected";
    return d;
  }
};

// Goals are free: two straight moves solve it.
sim::SceneSpec free_goals() {
  return test::make_scene({{-0.2, 0.0, 0.0}, {0.2, 0.0, 0.0}},
                          {{-0.2, 0.15, 0.0}, {0.15, -0.15, 0.0}});
}

EpisodeParams quick_params() {
  EpisodeParams p;
  p.view = test::test_view();
  p.perception.segmentation.method = graph::SegmentationMethod::kOracle;
  p.perception.alignment = AlignmentMethod::kOracle;
  return p;
}

TEST(Episode, GroundTruthMovesSucceed) {
  StraightToGoal policy;
  TeleportExecutor teleport;
  Rng rng(0);
  int observed = 0;
  const EpisodeResult r =
      run_episode(free_goals(), test::test_camera(), policy, teleport, quick_params(), rng,
                  [&](const EpisodeStep& st, const Perceived* per, const sim::World& w) {
                    ++observed;
                    EXPECT_EQ(per, nullptr);  // the policy does not use perception
                    EXPECT_TRUE(w.contains(st.object + 1));
                  });
  EXPECT_TRUE(r.stopped_by_policy);
  EXPECT_EQ(r.end_reason, EndReason::kPolicyStop);
  EXPECT_EQ(r.actions, 2);
  EXPECT_EQ(observed, 2);
  EXPECT_EQ(r.horizon, 4);  // 2K
  EXPECT_EQ(policy.horizons, (std::vector<int>{4, 3, 2}));
  ASSERT_EQ(r.success.size(), 3u);
  EXPECT_TRUE(r.success[0]) << "max error " << r.max_error;
  EXPECT_LT(r.final_error, 2e-3);
  EXPECT_EQ(r.decision_seconds.size(), 3u);
  EXPECT_GT(r.steps[0].true_error, r.steps[1].true_error);
}

TEST(Episode, FailedExecutionsGiveTheHorizonBackAndEndTheEpisode) {
  StraightToGoal policy;
  AlwaysFails ex;
  EpisodeParams p = quick_params();
  p.max_failed_executions = 3;
  Rng rng(0);
  const EpisodeResult r = run_episode(free_goals(), test::test_camera(), policy, ex, p, rng);
  EXPECT_EQ(ex.calls, 3);
  EXPECT_EQ(r.actions, 3);
  EXPECT_EQ(r.failed_executions, 3);
  EXPECT_EQ(r.failure_modes.at(FailureMode::kCollision), 3);
  EXPECT_EQ(r.end_reason, EndReason::kFailedExecutions);
  EXPECT_FALSE(r.out_of_budget);
  EXPECT_EQ(policy.horizons, (std::vector<int>{4, 4, 4}));  // nothing spent
  EXPECT_FALSE(r.success[2]);
  for (const EpisodeStep& st : r.steps) EXPECT_EQ(st.execution.failure, "dropped it");
}

TEST(Episode, FlakyExecutorSpendsTheBudgetOnlyOnSuccesses) {
  StraightToGoal policy;
  Flaky ex;
  EpisodeParams p = quick_params();
  p.horizon = HorizonMode::kObjectsPlusOne;  // h = 3
  Rng rng(0);
  const EpisodeResult r = run_episode(free_goals(), test::test_camera(), policy, ex, p, rng);
  EXPECT_EQ(r.horizon, 3);
  EXPECT_TRUE(r.out_of_budget);
  EXPECT_EQ(r.end_reason, EndReason::kOutOfBudget);
  EXPECT_EQ(r.actions, 5);  // ok, fail, ok, fail, ok
  EXPECT_EQ(r.failed_executions, 2);
  EXPECT_EQ(policy.horizons, (std::vector<int>{3, 2, 2, 1, 1}));
}

TEST(Episode, PlannerWithPerceptionSolvesARenderedSwap) {
  // Two objects that must trade places, seen by the camera, segmented and aligned; the planner
  // with scripted heads and a geometric collision test; the teleport executor.
  const sim::SceneSpec scene =
      test::make_scene({{-0.1, 0.0, 0.0}, {0.1, 0.0, 0.0}}, {{0.1, 0.0, 0.0}, {-0.1, 0.0, 0.0}});
  test::ScriptedModel model;
  test::GeometricCollision collision(0.015f);
  PlannerConfig cfg;
  cfg.n_rollouts = 8;
  cfg.num_proposals = 16;
  // Partial views: a neighbour's move changes what is occluded, so the observed centroid of an
  // object at its goal can move by several millimetres.
  cfg.stop_tolerance = 0.01;
  NerpPlanner planner(cfg, model, &collision);
  TeleportExecutor teleport;
  for (const auto seg : {graph::SegmentationMethod::kOracle, graph::SegmentationMethod::kPcl}) {
    EpisodeParams p = quick_params();
    p.perception.segmentation.method = seg;
    p.perception.alignment = seg == graph::SegmentationMethod::kOracle ? AlignmentMethod::kOracle
                                                                       : AlignmentMethod::kFeatures;
    Rng rng(1);
    std::vector<double> seen_errors;
    const EpisodeResult r =
        run_episode(scene, test::test_camera(), planner, teleport, p, rng,
                    [&](const EpisodeStep& st, const Perceived* per, const sim::World&) {
                      ASSERT_NE(per, nullptr);
                      EXPECT_EQ(per->num_nodes(), 2);
                      seen_errors.push_back(st.true_error);
                    });
    EXPECT_TRUE(r.stopped_by_policy) << r.end_reason;
    EXPECT_TRUE(r.success[1]) << "max error " << r.max_error;  // 1 cm
    EXPECT_GE(r.actions, 3);                                   // a swap needs a storage move
    EXPECT_LE(r.actions, 4);
    EXPECT_FALSE(r.steps.front().decision.to_goal);
    EXPECT_EQ(r.horizon, 4);
  }
}

TEST(Episode, ConfigKeys) {
  Config c = Config::parse(
      "horizon: k+1\nmax_failed_executions: 2\nthresholds: [0.01]\nrender_scale: 0.25\n"
      "new_pose_per_observation: true\nfailed_moves: keep_until_unblocked\n"
      "camera: {width: 320, height: 240, fx: 300, fy: 300, "
      "cx: 159.5, cy: 119.5, distance: [0.8, 0.9]}\nperception: {alignment: oracle}\n",
      "e.yaml");
  const EpisodeParams p = EpisodeParams::from_config(c);
  EXPECT_EQ(p.horizon, HorizonMode::kObjectsPlusOne);
  EXPECT_EQ(p.max_failed_executions, 2);
  EXPECT_EQ(p.thresholds, std::vector<double>{0.01});
  EXPECT_DOUBLE_EQ(p.view.render_scale, 0.25);
  EXPECT_TRUE(p.new_pose_per_observation);
  EXPECT_EQ(p.failed_moves, FailedMoveForget::kWhenUnblocked);
  EXPECT_EQ(EpisodeParams{}.failed_moves, FailedMoveForget::kOnSuccess);
  EXPECT_EQ(p.view.camera.width, 320);
  EXPECT_DOUBLE_EQ(p.poses.distance.lo, 0.8);
  EXPECT_EQ(p.perception.alignment, AlignmentMethod::kOracle);
  EXPECT_NO_THROW(c.check_unknown_keys());
  for (const char* bad : {"horizon: 3k\n", "camera: {distance: [1.0, 0.5]}\n", "thresholds: []\n",
                          "failed_moves: never\n"}) {
    try {
      EpisodeParams::from_config(Config::parse(bad, "e.yaml"));
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("e.yaml"), std::string::npos) << e.what();
    }
  }
}

TEST(Episode, DecisionsWithoutAMoveAreCountedAsFailuresByMode) {
  NoMove policy;
  AlwaysFails ex;
  EpisodeParams p = quick_params();
  p.max_failed_executions = 2;
  Rng rng(0);
  const EpisodeResult r = run_episode(free_goals(), test::test_camera(), policy, ex, p, rng);
  EXPECT_EQ(ex.calls, 0);  // nothing to carry out
  EXPECT_EQ(r.failed_executions, 2);
  EXPECT_EQ(r.failure_modes.at(FailureMode::kNoAction), 2);
  EXPECT_EQ(r.end_reason, EndReason::kFailedExecutions);
  EXPECT_EQ(r.steps[0].execution.failure, "every proposal rejected");
}

// A perception policy that sends the first node away from its goal there, and records which
// failed moves the runner showed it.
class PerceivedToGoal : public Policy {
 public:
  std::string name() const override { return "perceived"; }
  Decision decide(const DecisionContext& ctx, Rng&) override {
    seen.push_back(ctx.failed_moves ? *ctx.failed_moves : std::vector<FailedMove>{});
    Decision d;
    const Mat& v = ctx.perceived->graph.nodes;
    for (int i = 0; i < ctx.perceived->num_nodes(); ++i) {
      const Vec3 delta = (v.block<1, 3>(i, 3) - v.block<1, 3>(i, 0)).transpose();
      if (delta.head<2>().norm() > 0.003f) {
        d.node = i;
        d.delta = Vec3(delta.x(), delta.y(), 0);
        tried.push_back(v.block<1, 3>(i, 0).transpose());
        return d;
      }
    }
    d.stop = true;
    return d;
  }
  std::vector<std::vector<FailedMove>> seen;
  std::vector<Vec3> tried;  // p_t of every node sent
};

// The runner tells the policy which moves failed since the last success: one after a failure,
// none again once a move succeeded (the scene changed).
TEST(Episode, FailedMovesAreShownUntilAMoveSucceeds) {
  PerceivedToGoal policy;
  Flaky ex;  // ok, fail, ok, fail, ...
  EpisodeParams p = quick_params();
  p.horizon = HorizonMode::kObjectsPlusOne;  // h = 3
  Rng rng(0);
  const EpisodeResult r = run_episode(free_goals(), test::test_camera(), policy, ex, p, rng);
  ASSERT_EQ(r.actions, 5);
  ASSERT_EQ(policy.seen.size(), 5u);
  const std::vector<std::size_t> want{0, 0, 1, 0, 1};
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(policy.seen[k].size(), want[k]) << k;
  // The failed move of decision 2 (index 1), as shown to decision 3: from p_t, by its delta.
  const FailedMove& f = policy.seen[2][0];
  EXPECT_LT((f.from - policy.tried[1]).norm(), 1e-6f);
  EXPECT_LT((f.to - f.from - r.steps[1].decision.delta).norm(), 1e-6f);
}

// episode.failed_moves: keep_until_unblocked forgets, after a success, only the failed moves
// whose destination lay within kUnblockRadius of where the moved object stood, and the moved
// object's own; forget_on_success forgets all.
TEST(Episode, ASuccessForgetsOnlyTheFailedMovesItMayHaveUnblocked) {
  const std::vector<FailedMove> failed{
      {Vec3(0.0f, 0.0f, 0.02f), Vec3(0.3f, 0.0f, 0.02f)},     // to: 5 cm from the move's origin
      {Vec3(0.1f, 0.1f, 0.02f), Vec3(-0.2f, 0.1f, 0.02f)},    // to: 50 cm away
      {Vec3(0.2f, -0.2f, 0.02f), Vec3(0.25f, -0.1f, 0.02f)},  // to: 15.8 cm away
  };
  std::vector<FailedMove> kept = failed;
  forget_failed_moves(kept, Vec3(0.3f, 0.05f, 0.02f), FailedMoveForget::kWhenUnblocked);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].to, failed[1].to);
  EXPECT_EQ(kept[1].to, failed[2].to);
  // The third move's own object moved: its failure no longer describes it.
  forget_failed_moves(kept, Vec3(0.21f, -0.2f, 0.02f), FailedMoveForget::kWhenUnblocked);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].to, failed[1].to);
  std::vector<FailedMove> all = failed;
  forget_failed_moves(all, Vec3(0.3f, 0.05f, 0.02f), FailedMoveForget::kOnSuccess);
  EXPECT_TRUE(all.empty());
}

// perception.table estimated: the planner works in the table frame perceived in the target
// view (a few millimetres and a fraction of a degree off the true one), its extents are the
// camera's view of the table, the executor gets the move in the world frame, and the
// failed-move memory stays in the planner's frame.
TEST(Episode, EstimatedTableFrameCarriesThePlanIntoTheWorld) {
  const sim::SceneSpec scene =
      test::make_scene({{-0.1, 0.0, 0.0}, {0.1, 0.0, 0.0}}, {{0.1, 0.0, 0.0}, {-0.1, 0.0, 0.0}});
  test::ScriptedModel model;
  test::GeometricCollision collision(0.015f);
  PlannerConfig cfg;
  cfg.n_rollouts = 8;
  cfg.stop_tolerance = 0.01;
  NerpPlanner planner(cfg, model, &collision);
  TeleportExecutor teleport;
  EpisodeParams p = quick_params();
  p.perception.segmentation.method = graph::SegmentationMethod::kPcl;
  p.perception.alignment = AlignmentMethod::kFeatures;
  p.perception.table = TableSource::kEstimated;
  Rng rng(1);
  std::vector<Vec3> world_deltas;
  const EpisodeResult r = run_episode(
      scene, test::test_camera(), planner, teleport, p, rng,
      [&](const EpisodeStep& st, const Perceived* per, const sim::World& world) {
        ASSERT_NE(per, nullptr);
        // The observer sees the nodes and the move in the world frame: after the step an
        // object stands where p_t + δ says.
        if (st.decision.node < 0 || !st.execution.ok) return;
        const Vec3 p_t = per->graph.nodes.block<1, 3>(st.decision.node, 0).transpose();
        const Eigen::Vector2d to = (p_t + st.decision.delta).head<2>().cast<double>();
        double nearest = 1e9;
        for (int k = 0; k < scene.size(); ++k)
          nearest = std::min(nearest, (world.pose(k + 1).translation().head<2>() - to).norm());
        EXPECT_LT(nearest, 0.02) << "no object where the move went: not in the world frame";
        world_deltas.push_back(st.decision.delta);
      });
  EXPECT_TRUE(r.stopped_by_policy) << r.end_reason;
  EXPECT_TRUE(r.success[1]) << "max error " << r.max_error;
  EXPECT_GE(r.actions, 3);
  EXPECT_GT(r.table.inliers, 0);
  EXPECT_GE(r.table_extent_error, 0);
  const Eigen::Isometry3d& f = r.table.frame_from_table;
  EXPECT_LT(std::abs(f.translation().z()), 0.003);
  EXPECT_GT(f.linear().col(2).z(), std::cos(M_PI / 180));
  // The true table frame gives the same plan up to the estimate's small rotation and offset.
  EpisodeParams t = p;
  t.perception.table = TableSource::kTrue;
  Rng rng_true(1);
  const EpisodeResult rt = run_episode(scene, test::test_camera(), planner, teleport, t, rng_true);
  EXPECT_EQ(rt.table_extent_error, -1);
  EXPECT_EQ(rt.table.inliers, 0);
  ASSERT_FALSE(rt.steps.empty());
  ASSERT_FALSE(world_deltas.empty());
  EXPECT_LT((world_deltas[0] - rt.steps[0].decision.delta).head<2>().norm(), 0.01f);
}

TEST(Episode, FailedMovesStayInThePlannersFrameWithAnEstimatedTable) {
  PerceivedToGoal policy;
  Flaky ex;
  EpisodeParams p = quick_params();
  p.horizon = HorizonMode::kObjectsPlusOne;
  p.perception.table = TableSource::kEstimated;
  Rng rng(0);
  const EpisodeResult r = run_episode(free_goals(), test::test_camera(), policy, ex, p, rng);
  ASSERT_GE(policy.seen.size(), 3u);
  ASSERT_EQ(policy.seen[2].size(), 1u);
  const FailedMove& f = policy.seen[2][0];
  EXPECT_LT((f.from - policy.tried[1]).norm(), 1e-6f);  // the planner's own p_t
  // The step records the move in the world frame: the planner's δ rotated by the estimate.
  const Vec3 planned = f.to - f.from;
  const Vec3 world = r.steps[1].decision.delta;
  EXPECT_NEAR(planned.norm(), world.norm(), 1e-5f);
  const Vec3 back =
      (r.table.frame_from_table.linear().transpose() * world.cast<double>()).cast<float>();
  EXPECT_LT((back - planned).norm(), 1e-5f);
}

}  // namespace
}  // namespace nerp::plan
