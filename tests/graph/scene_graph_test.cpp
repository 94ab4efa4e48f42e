#include "graph/scene_graph.h"

#include <gtest/gtest.h>

#include "graph/segment_oracle.h"
#include "graph/segment_pcl.h"
#include "graph_test_util.h"

namespace nerp::graph {
namespace {

using test::error_of;

Segment segment_at(float x, float y, float z) {
  Segment s;
  s.points.resize(2, 3);
  s.points << x - 0.01f, y, z, x + 0.01f, y, z;  // centroid (x, y, z)
  s.rgb = Mat::Zero(2, 3);
  s.indices = {0, 1};
  return s;
}

TEST(SceneGraph, NodesAreCentroidPairsInMatchOrder) {
  const std::vector<Segment> now = {segment_at(1, 2, 3), segment_at(4, 5, 6), segment_at(7, 8, 9)};
  const std::vector<Segment> goal = {segment_at(-1, -2, -3), segment_at(-4, -5, -6)};
  Alignment al;
  al.matches = {{0, 1}, {2, 0}};
  al.unmatched_current = {1};
  const SceneGraph g = build_scene_graph(now, goal, al);
  ASSERT_EQ(g.num_nodes(), 2);
  ASSERT_EQ(g.nodes.cols(), 6);
  Mat expected(2, 6);
  expected << 1, 2, 3, -4, -5, -6,  //
      7, 8, 9, -1, -2, -3;
  EXPECT_TRUE(g.nodes.isApprox(expected, 1e-6f)) << g.nodes;
  EXPECT_EQ(g.current_segment, (std::vector<int>{0, 2}));
  EXPECT_EQ(g.target_segment, (std::vector<int>{1, 0}));

  EXPECT_EQ(build_scene_graph(now, goal, Alignment{}).num_nodes(), 0);
}

TEST(SceneGraph, FromTwoPclObservations) {
  Rng rng = Rng(31).split("graph");
  const auto solids = test::five_objects();
  const auto goal_solids = test::permuted(solids, rng);
  const ObservedCloud now_cloud = test::make_scene(solids, rng);
  const ObservedCloud goal_cloud = test::make_scene(goal_solids, rng);
  const auto now = segment_pcl(now_cloud, {}), goal = segment_pcl(goal_cloud, {});
  const SceneGraph g = build_scene_graph(now, goal, align_segments(now, goal));
  ASSERT_EQ(g.num_nodes(), 5);

  // Each node's p_t and p_T are its object's centroids now and in the target, as the oracle
  // segmentation sees them (the pcl crop of the bottom 5 mm lifts them by a few millimetres).
  const auto oracle_now = segment_oracle(now_cloud), oracle_goal = segment_oracle(goal_cloud);
  for (int k = 0; k < g.num_nodes(); ++k) {
    const int id = test::majority_id(now[g.current_segment[k]], now_cloud.ids);
    const Vec3 p_t = oracle_now[id - 1].centroid(), p_T = oracle_goal[id - 1].centroid();
    EXPECT_LT((g.nodes.row(k).head<3>().transpose() - p_t).norm(), 0.005f) << "node " << k;
    EXPECT_LT((g.nodes.row(k).tail<3>().transpose() - p_T).norm(), 0.005f) << "node " << k;
    // p_T is where the next object stood at the start (the derangement of permuted()).
    const auto& next = solids[id % solids.size()];
    EXPECT_NEAR(g.nodes(k, 3), next.x, 0.01f);
    EXPECT_NEAR(g.nodes(k, 4), next.y, 0.01f);
  }
}

TEST(SceneGraph, RejectsMatchesOutsideTheSegments) {
  const std::vector<Segment> now = {segment_at(0, 0, 0)}, goal = {segment_at(1, 1, 1)};
  Alignment al;
  al.matches = {{0, 3}};
  EXPECT_NE(error_of([&] { build_scene_graph(now, goal, al); }).find("matches[0] (0, 3)"),
            std::string::npos);
  al.matches = {{0, 0}};
  const std::vector<Segment> empty = {Segment{}};
  EXPECT_NE(error_of([&] { build_scene_graph(empty, goal, al); }).find("non-empty"),
            std::string::npos);
}

}  // namespace
}  // namespace nerp::graph
