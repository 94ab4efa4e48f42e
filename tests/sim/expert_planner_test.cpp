#include "sim/expert_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"

namespace nerp::sim {
namespace {

SceneSpec two_object_swap() {
  SceneSpec s;
  s.table = TableSpec{0.8, 0.6, 0.04};
  s.shapes = {make_shape(ShapeFamily::kBox, {0.08, 0.08, 0.08}),
              make_shape(ShapeFamily::kCylinder, {0.04, 0.1})};
  s.initial = {{-0.1, 0, 0.2}, {0.1, 0, 0}};
  s.target = {{0.1, 0, 0.2}, {-0.1, 0, 0}};
  return s;
}

TEST(ExpertPlanner, SolvesTwoObjectSwapInThreeMoves) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    Rng rng(seed);
    const SceneSpec s = two_object_swap();
    const ExpertResult r = solve_with_expert(s, rng);
    ASSERT_TRUE(r.success) << "seed " << seed;
    ASSERT_EQ(r.steps.size(), 3u) << "seed " << seed;
    EXPECT_FALSE(r.steps[0].to_goal);  // the occupant goes to storage first
    EXPECT_TRUE(r.steps[1].to_goal);
    EXPECT_TRUE(r.steps[2].to_goal);
    EXPECT_EQ(r.steps[1].object, 1 - r.steps[0].object);
    for (const ExpertStep& st : r.steps) {
      EXPECT_DOUBLE_EQ(st.translation.x(), st.to.x - st.from.x);
      EXPECT_DOUBLE_EQ(st.translation.z(), 0.0);
      EXPECT_DOUBLE_EQ(st.yaw_change, 0.0);
    }
    for (int k = 0; k < 2; ++k) EXPECT_EQ(r.final_poses[k], s.target[k]);
  }
}

TEST(ExpertPlanner, StepsReplayToTheTargetWithoutCollisions) {
  SceneSampler sampler{SceneSamplerParams{}};
  Rng rng(17);
  int solved = 0;
  for (int k = 0; k < 10; ++k) {
    const auto scene = sampler.sample(rng);
    if (!scene) continue;
    Rng er(k);
    const ExpertResult r = solve_with_expert(*scene, er);
    EXPECT_LE(static_cast<int>(r.steps.size()), 2 * scene->size());
    World w = build_world(*scene, scene->initial);
    for (const ExpertStep& st : r.steps) {
      EXPECT_EQ(PlanarPose::from_isometry(w.pose(st.object + 1)).x, st.from.x);
      w.set_pose(st.object + 1, st.to);
      EXPECT_TRUE(w.colliding_with(st.object + 1).empty());
      EXPECT_TRUE(w.on_table(st.object + 1));
    }
    solved += r.success;
  }
  EXPECT_GE(solved, 5);
}

TEST(ExpertPlanner, BadParamsAreRejected) {
  Rng rng(0);
  ExpertParams p;
  p.max_steps = -1;
  EXPECT_THROW(solve_with_expert(two_object_swap(), rng, p), Error);
}

// The paper's Table I number for the expert (500 problems of 5 objects: 90.67%, 8.41 steps),
// for both selection policies, on the default tables and on small ones (a fifth as many problems
// there: crowded tables make failed storage searches, which cost most). Slow (~5 min on this
// machine, nearly all of it the small tables): run with
// --gtest_also_run_disabled_tests. NERP_EXPERT_PROBLEMS overrides the count.
TEST(ExpertPlanner, DISABLED_SuccessRateOver500Problems) {
  const char* env = std::getenv("NERP_EXPERT_PROBLEMS");
  const int count = env ? std::atoi(env) : 500;
  for (const bool small : {false, true}) {
    for (const bool reselect : {false, true}) {
      SceneSamplerParams scenes;
      if (small) {
        scenes.table_size_x = {0.4, 0.55};
        scenes.table_size_y = {0.3, 0.4};
      }
      ExpertParams params;
      params.reselect_each_step = reselect;
      const ExpertEvaluation ev =
          evaluate_expert(scenes, small ? std::max(1, count / 5) : count, Rng(1), params);
      std::printf(
          "[ expert ] tables x [%.2f, %.2f] y [%.2f, %.2f], %s: %d problems (%d skipped): "
          "success %.2f%%, steps %.2f +- %.2f\n",
          scenes.table_size_x.lo, scenes.table_size_x.hi, scenes.table_size_y.lo,
          scenes.table_size_y.hi, reselect ? "reselect each step" : "sticky selection", ev.problems,
          ev.skipped, 100 * ev.success_rate, ev.mean_steps, ev.std_steps);
      if (!small) {
        EXPECT_GT(ev.success_rate, 0.5);
      }
    }
  }
}

}  // namespace
}  // namespace nerp::sim
