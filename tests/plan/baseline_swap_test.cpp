// The three baselines on a tiny hand-made problem: two objects that must swap places, so one
// of them has to go to storage first. Episodes run through the real runner, camera, perception
// (oracle segmentation and alignment) and teleport executor.
#include <gtest/gtest.h>

#include "plan/baseline_expert.h"
#include "plan/baseline_heuristic.h"
#include "plan/baseline_random.h"
#include "plan/episode.h"
#include "plan/teleport_executor.h"
#include "plan_test_util.h"
#include "sim/camera.h"

namespace nerp::plan {
namespace {

sim::SceneSpec two_object_swap() {
  sim::SceneSpec s;
  s.table = sim::TableSpec{0.6, 0.45, 0.04};
  s.shapes = {sim::make_shape(sim::ShapeFamily::kBox, {0.07, 0.07, 0.07}, {0.8f, 0.2f, 0.2f}),
              sim::make_shape(sim::ShapeFamily::kCylinder, {0.035, 0.09}, {0.2f, 0.3f, 0.8f})};
  s.initial = {{-0.12, 0.02, 0.3}, {0.12, -0.01, 0}};
  s.target = {{0.12, -0.01, 0.3}, {-0.12, 0.02, 0}};
  return s;
}

Eigen::Isometry3d camera_pose() {
  return sim::RayCastCamera::look_at({0.05, -0.55, 0.75}, {0, 0, 0});
}

EpisodeParams oracle_episode() {
  EpisodeParams p;
  p.perception.segmentation.method = graph::SegmentationMethod::kOracle;
  p.perception.alignment = AlignmentMethod::kOracle;
  return p;
}

// Dropped from World's default 3 cm, objects bounce and slide by up to ~8 mm while they settle,
// more than the 5 mm success radius; from 2 mm (the executor's default) within ~1 mm.
TeleportParams low_drop() {
  TeleportParams p;
  p.settle.drop_height = 0.002;
  return p;
}

EpisodeResult run(Policy& policy, std::uint64_t seed) {
  TeleportExecutor teleport(low_drop());
  Rng rng(seed);
  return run_episode(two_object_swap(), camera_pose(), policy, teleport, oracle_episode(), rng);
}

TEST(BaselineExpert, SolvesTheSwapWithAStorageMoveFirst) {
  ExpertPolicy expert;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const EpisodeResult r = run(expert, seed);
    ASSERT_FALSE(r.success.empty());
    EXPECT_TRUE(r.success[0]) << "seed " << seed << ": max error " << r.max_error;
    EXPECT_EQ(r.failed_executions, 0);
    EXPECT_LE(r.actions, 2 * 2);  // the horizon 2|K|
    ASSERT_GE(r.steps.size(), 3u);
    EXPECT_FALSE(r.steps[0].decision.to_goal);  // the occupant goes to storage first
    EXPECT_TRUE(r.steps[1].decision.to_goal);
    EXPECT_EQ(r.steps[1].object, 1 - r.steps[0].object);
  }
}

TEST(BaselineExpert, StopsAtOnceWhenEverythingIsAtItsGoal) {
  sim::SceneSpec s = two_object_swap();
  s.initial = s.target;
  ExpertPolicy expert;
  TeleportExecutor teleport(low_drop());
  Rng rng(1);
  const EpisodeResult r = run_episode(s, camera_pose(), expert, teleport, oracle_episode(), rng);
  EXPECT_EQ(r.actions, 0);
  EXPECT_TRUE(r.stopped_by_policy);
  EXPECT_TRUE(r.success[0]);
}

TEST(BaselineExpert, NeedsTheGroundTruth) {
  ExpertPolicy expert;
  DecisionContext ctx;
  Rng rng(0);
  EXPECT_THROW(expert.decide(ctx, rng), Error);
}

// Perceived centroids of partial views are biased towards the camera by a few millimetres, by
// different amounts at the start and at the target, so within the budget of 2|K| = 4 moves (3
// for the swap) the perception-based baselines end within 1 cm, not always within 5 mm.
TEST(BaselineHeuristic, SolvesTheSwapWithOraclePerceptionAndACloudGapChecker) {
  const CloudGapPairModel gap(0.005);
  HeuristicPolicy heuristic(HeuristicParams{}, &gap);
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const EpisodeResult r = run(heuristic, seed);
    EXPECT_TRUE(r.success[1]) << "seed " << seed << ": max error " << r.max_error;
    EXPECT_LE(r.actions, 4);
    EXPECT_EQ(r.failed_executions, 0) << "seed " << seed;
    ASSERT_FALSE(r.steps.empty());
    EXPECT_FALSE(r.steps[0].decision.to_goal) << "the first target is occupied";
  }
}

TEST(BaselineHeuristic, WithoutACollisionTestItWalksIntoTheOccupant) {
  HeuristicPolicy blind(HeuristicParams{}, nullptr);
  const EpisodeResult r = run(blind, 0);
  ASSERT_FALSE(r.steps.empty());
  EXPECT_TRUE(r.steps[0].decision.to_goal);
  EXPECT_FALSE(r.steps[0].execution.ok);  // the target is occupied: the teleport fails
  EXPECT_FALSE(r.success[0]);
}

// The matched settings (issue 15): with NeRP's failed-move memory a blind heuristic does not
// walk into the same occupant twice, and with no-action retries it does not give up when
// nothing is left to try: the runner counts the no-action steps until max_failed_executions.
TEST(BaselineHeuristic, MatchedFailedMoveMemoryAndNoActionRetries) {
  HeuristicParams p;
  p.failed_move_radius = 0.03;
  p.no_action_retry = true;
  HeuristicPolicy blind(p, nullptr);
  const EpisodeResult r = run(blind, 0);
  ASSERT_EQ(r.steps.size(), 3u);
  // Both goal moves are tried once each (the targets are occupied), never the same one twice.
  EXPECT_FALSE(r.steps[0].execution.ok);
  EXPECT_FALSE(r.steps[1].execution.ok);
  EXPECT_NE(r.steps[0].decision.node, r.steps[1].decision.node);
  // Then nothing is left: no action instead of a stop, and the episode ends on the failures.
  EXPECT_EQ(r.steps[2].decision.node, -1);
  EXPECT_FALSE(r.stopped_by_policy);
  EXPECT_EQ(r.end_reason, plan::EndReason::kFailedExecutions);
  EXPECT_EQ(r.failure_modes.at(plan::FailureMode::kNoAction), 1);
  // Without retries the same memory ends the episode with the policy's stop.
  p.no_action_retry = false;
  HeuristicPolicy stops(p, nullptr);
  const EpisodeResult s = run(stops, 0);
  EXPECT_EQ(s.steps.size(), 2u);
  EXPECT_TRUE(s.stopped_by_policy);
}

TEST(BaselineRandom, MatchedFailedMoveMemoryAndNoActionRetries) {
  RandomRolloutParams p;
  p.n_rollouts = 16;
  p.heuristic.failed_move_radius = 0.03;
  p.heuristic.no_action_retry = true;
  RandomRolloutPolicy blind(p, nullptr);
  const EpisodeResult r = run(blind, 0);
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_NE(r.steps[0].decision.node, r.steps[1].decision.node);
  EXPECT_EQ(r.steps[2].decision.node, -1);
  EXPECT_EQ(r.steps[2].decision.rollouts, 16);
  EXPECT_EQ(r.end_reason, plan::EndReason::kFailedExecutions);
}

TEST(BaselineRandom, SolvesTheSwapWithRollouts) {
  const CloudGapPairModel gap(0.005);
  RandomRolloutParams p;
  p.n_rollouts = 4;
  RandomRolloutPolicy random(p, &gap);
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const EpisodeResult r = run(random, seed);
    EXPECT_TRUE(r.success[1]) << "seed " << seed << ": max error " << r.max_error;
    ASSERT_FALSE(r.steps.empty());
    EXPECT_EQ(r.steps[0].decision.rollouts, 4);
    EXPECT_GE(r.steps[0].decision.rollout_error, 0.0);
  }
}

// The heuristic rule on an imagined scene of two discs of points.
// 6 rings of 48 points: neighbours on the rim are < 5 mm apart for radius 0.04.
Mat disc(float x, float y, float radius) {  // (288, 3)
  Mat c(288, 3);
  for (int k = 0; k < 288; ++k) {
    const float a = 6.2831853f * static_cast<float>(k % 48) / 48, r = radius * (1 + k / 48) / 6;
    c.row(k) << x + r * std::cos(a), y + r * std::sin(a), 0.03f;
  }
  return c;
}

TEST(HeuristicStep, MovesTheOccupantToAFreeSpotThenTheObjectToItsTarget) {
  const sim::TableSpec table{0.6, 0.45, 0.04};
  Mat nodes(2, 6);
  nodes << -0.1f, 0, 0.03f, 0.1f, 0, 0.03f,  //
      0.1f, 0, 0.03f, -0.1f, 0, 0.03f;
  const std::vector<Mat> clouds = {disc(-0.1f, 0, 0.04f), disc(0.1f, 0, 0.04f)};
  const CloudGapPairModel gap(0.005, 512);
  CollisionChecker checker(&gap, 0.5, 0.02, 0.005);
  Rng rng(3);
  checker.set_scene(clouds, table, rng);
  Mat offsets = Mat::Zero(2, 3);
  const auto first = heuristic_step(nodes, offsets, 0, checker, table, HeuristicParams{}, rng);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->node, 1);
  EXPECT_FALSE(first->to_goal);
  EXPECT_FLOAT_EQ(first->delta.z(), 0);
  // The storage spot is clear of node 0 where it is and at its target: the discs (radius 0.04)
  // do not overlap, and with the 5 mm gap their rims stay apart by nearly that.
  const Vec3 spot = nodes.row(1).head<3>().transpose() + first->delta;
  EXPECT_GT((spot.head<2>() - Eigen::Vector2f(-0.1f, 0)).norm(), 0.084f);
  EXPECT_GT((spot.head<2>() - Eigen::Vector2f(0.1f, 0)).norm(), 0.084f);
  EXPECT_TRUE(checker.on_table(1, first->delta));
  offsets.row(1) = first->delta.transpose();
  const auto second = heuristic_step(nodes, offsets, 0, checker, table, HeuristicParams{}, rng);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->node, 0);
  EXPECT_TRUE(second->to_goal);
  EXPECT_NEAR(second->delta.x(), 0.2f, 1e-6);
  offsets.row(0) = second->delta.transpose();
  EXPECT_NEAR(imagined_error(nodes, offsets), (spot - Vec3(-0.1f, 0, 0.03f)).norm(), 1e-5);
}

// A height difference between the two views (an object segmented differently in each) is no
// error a planar move could remove: the baselines' goal tests and imagined errors are planar.
TEST(BaselineHeuristic, AHeightDifferenceBetweenTheViewsIsAtTheGoal) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  Perceived higher = test::hand_made({{0, 0, 0}, {0.2f, 0, 0}}, {{0.001f, 0, 0}, {0.2f, 0, 0}});
  higher.graph.nodes(0, 5) += 0.005f;
  higher.graph.nodes(1, 5) -= 0.004f;
  DecisionContext ctx;
  ctx.perceived = &higher;
  ctx.table = &table;
  ctx.horizon_left = 4;
  HeuristicPolicy heuristic(HeuristicParams{}, nullptr);
  Rng rng(0);
  EXPECT_TRUE(heuristic.decide(ctx, rng).stop);
  RandomRolloutPolicy random(RandomRolloutParams{}, nullptr);
  EXPECT_TRUE(random.decide(ctx, rng).stop);
  EXPECT_NEAR(imagined_error(higher.graph.nodes, Mat::Zero(2, 3)), 0.001, 1e-6);
}

TEST(HeuristicStep, GivesUpWhenTheTableHasNoRoomForStorage) {
  const sim::TableSpec table{0.22, 0.1, 0.04};  // just the two discs fit, 4 cm apart
  Mat nodes(2, 6);
  nodes << -0.06f, 0, 0.03f, 0.06f, 0, 0.03f,  //
      0.06f, 0, 0.03f, -0.06f, 0, 0.03f;
  const std::vector<Mat> clouds = {disc(-0.06f, 0, 0.04f), disc(0.06f, 0, 0.04f)};
  const CloudGapPairModel gap(0.005, 512);
  CollisionChecker checker(&gap, 0.5, 0.02, 0.005);
  Rng rng(3);
  checker.set_scene(clouds, table, rng);
  HeuristicParams p;
  p.storage_rounds = 2;
  EXPECT_FALSE(heuristic_step(nodes, Mat::Zero(2, 3), 0, checker, table, p, rng).has_value());
  // Without the collision test the target counts as free.
  CollisionChecker blind(nullptr, 0.5, 0.02, 0.005);
  blind.set_scene(clouds, table, rng);
  const auto step = heuristic_step(nodes, Mat::Zero(2, 3), 0, blind, table, p, rng);
  ASSERT_TRUE(step.has_value());
  EXPECT_TRUE(step->to_goal);
}

TEST(CloudGapPairModel, CollidesExactlyWhenPointsComeCloserThanTheGap) {
  const CloudGapPairModel gap(0.01);
  Rng rng(0);
  const Mat a = disc(0, 0, 0.04f);
  const std::vector<float> p = gap.probabilities(
      {{a, disc(0.085f, 0, 0.04f)}, {a, disc(0.095f, 0, 0.04f)}, {a, disc(0, 0, 0.02f)}}, rng);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], 1.0f);  // rims 5 mm apart
  EXPECT_EQ(p[1], 0.0f);  // rims 15 mm apart
  EXPECT_EQ(p[2], 1.0f);  // nested
}

}  // namespace
}  // namespace nerp::plan
