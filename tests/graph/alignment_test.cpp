#include "graph/alignment.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "graph/segment_oracle.h"
#include "graph/segment_pcl.h"
#include "graph_test_util.h"

namespace nerp::graph {
namespace {

using test::error_of;
using test::majority_id;

struct Observed {
  ObservedCloud cloud;
  std::vector<Segment> segments;
};

Observed observe_pcl(const std::vector<test::SolidSpec>& solids, Rng& rng,
                     const test::SceneOptions& options = {}) {
  Observed o;
  o.cloud = test::make_scene(solids, rng, options);
  o.segments = segment_pcl(o.cloud, {});
  return o;
}

// Every match pairs segments of the same true object.
void expect_correct(const Alignment& al, const Observed& now, const Observed& goal) {
  for (const auto& [i, j] : al.matches) {
    EXPECT_EQ(majority_id(now.segments[i], now.cloud.ids),
              majority_id(goal.segments[j], goal.cloud.ids))
        << "match (" << i << ", " << j << ")";
  }
}

TEST(Alignment, RecoversThePermutationOfAShuffledScene) {
  for (double noise : {0.0, 0.001}) {
    Rng rng = Rng(21).split("permuted").split(noise > 0);
    test::SceneOptions options;
    options.noise = noise;
    const auto solids = test::five_objects();
    const Observed now = observe_pcl(solids, rng, options);
    const Observed goal = observe_pcl(test::permuted(solids, rng), rng, options);
    ASSERT_EQ(now.segments.size(), 5u);
    ASSERT_EQ(goal.segments.size(), 5u);

    const Alignment al = align_segments(now.segments, goal.segments);
    EXPECT_EQ(al.cost.rows(), 5);
    EXPECT_EQ(al.cost.cols(), 5);
    EXPECT_TRUE(al.complete());
    EXPECT_EQ(al.matches.size(), 5u);
    expect_correct(al, now, goal);
    // The order really was shuffled: the identity pairing is not the answer.
    EXPECT_FALSE(std::all_of(al.matches.begin(), al.matches.end(),
                             [](const auto& m) { return m.first == m.second; }));
  }
}

TEST(Alignment, AMissedObjectIsReportedUnmatched) {
  Rng rng = Rng(22).split("missed");
  const auto solids = test::five_objects();
  auto without_3 = test::permuted(solids, rng);
  without_3.erase(
      std::find_if(without_3.begin(), without_3.end(), [](const auto& s) { return s.id == 3; }));
  const Observed now = observe_pcl(solids, rng), goal = observe_pcl(without_3, rng);
  ASSERT_EQ(goal.segments.size(), 4u);

  Alignment al = align_segments(now.segments, goal.segments);
  EXPECT_EQ(al.matches.size(), 4u);
  ASSERT_EQ(al.unmatched_current.size(), 1u);
  EXPECT_EQ(majority_id(now.segments[al.unmatched_current[0]], now.cloud.ids), 3);
  EXPECT_TRUE(al.unmatched_target.empty());
  expect_correct(al, now, goal);

  // The other way round: the extra object is in the target.
  al = align_segments(goal.segments, now.segments);
  ASSERT_EQ(al.unmatched_target.size(), 1u);
  EXPECT_EQ(majority_id(now.segments[al.unmatched_target[0]], now.cloud.ids), 3);
}

TEST(Alignment, AMergedSegmentGivesAClearOutcome) {
  Rng rng = Rng(23).split("merged");
  const auto solids = test::five_objects();
  // In the target the two red objects (1 and 5) touch: one segment holds both.
  auto goal_solids = solids;
  goal_solids[4].x = goal_solids[0].x + 0.03f + 0.025f;
  goal_solids[4].y = goal_solids[0].y;
  goal_solids[0].yaw = 0;
  const Observed now = observe_pcl(solids, rng), goal = observe_pcl(goal_solids, rng);
  ASSERT_EQ(goal.segments.size(), 4u);

  const Alignment al = align_segments(now.segments, goal.segments);
  EXPECT_EQ(al.matches.size() + al.unmatched_current.size(), 5u);
  EXPECT_EQ(al.matches.size() + al.unmatched_target.size(), 4u);
  EXPECT_GE(al.unmatched_current.size(), 1u);
  for (const auto& [i, j] : al.matches) {
    const int id = majority_id(now.segments[i], now.cloud.ids);
    if (id != 1 && id != 5) {
      EXPECT_EQ(id, majority_id(goal.segments[j], goal.cloud.ids));
    }
  }
  for (int i : al.unmatched_current) {
    const int id = majority_id(now.segments[i], now.cloud.ids);
    EXPECT_TRUE(id == 1 || id == 5) << id;
  }
}

TEST(Alignment, TooDifferentPairsAreNotForcedTogether) {
  Rng rng = Rng(24).split("gate");
  auto solids = test::five_objects();
  const auto now = segment_oracle(test::make_scene({solids[0], solids[1]}, rng));
  const auto goal = segment_oracle(test::make_scene({solids[0], solids[2]}, rng));  // 2 -> 3
  const Alignment al = align_segments(now, goal);
  ASSERT_EQ(al.matches.size(), 1u);
  EXPECT_EQ(al.matches[0], std::make_pair(0, 0));
  EXPECT_EQ(al.unmatched_current, std::vector<int>{1});
  EXPECT_EQ(al.unmatched_target, std::vector<int>{1});
  EXPECT_GT(al.cost(1, 1), 0.5);

  AlignmentParams no_gate;
  no_gate.max_cost = 1;
  EXPECT_TRUE(align_segments(now, goal, no_gate).complete());
}

TEST(Alignment, EmptySidesAndBadInput) {
  Rng rng(25);
  const auto segs = segment_oracle(test::make_scene(test::five_objects(), rng));
  Alignment al = align_segments({}, segs);
  EXPECT_EQ(al.cost.rows(), 0);
  EXPECT_EQ(al.cost.cols(), 5);
  EXPECT_EQ(al.unmatched_target.size(), 5u);
  al = align_segments({}, {});
  EXPECT_TRUE(al.complete());
  EXPECT_TRUE(al.matches.empty());

  EXPECT_NE(error_of([&] { align_segments({Segment{}}, segs); }).find("current[0]"),
            std::string::npos);
  AlignmentParams p;
  p.max_cost = 0;
  EXPECT_NE(error_of([&] { align_segments(segs, segs, p); }).find("max_cost"), std::string::npos);
}

}  // namespace
}  // namespace nerp::graph
