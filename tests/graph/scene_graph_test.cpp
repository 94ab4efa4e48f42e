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

// The footprint radius: a ring of radius 4 cm is 4 cm whatever its height and wherever it sits;
// a 6 x 4 cm rectangle of points is its half diagonal; the graph takes each node's from its
// current segment (segment_at's two points 2 cm apart: 1 cm), not from its target's.
TEST(SceneGraph, FootprintRadiusIsTheCircleAboutTheBoxCentreOfTheCurrentSegment) {
  Segment ring;
  ring.points.resize(36, 3);
  for (int k = 0; k < 36; ++k) {
    const float t = 6.2831853f * static_cast<float>(k) / 36;
    ring.points.row(k) << 0.3f + 0.04f * std::cos(t), -0.2f + 0.04f * std::sin(t),
        0.01f * static_cast<float>(k % 3);
  }
  EXPECT_NEAR(ring.footprint_radius(), 0.04f, 1e-6f);
  Segment rect;
  rect.points.resize(4, 3);
  rect.points << 0, 0, 0, 0.06f, 0, 0, 0, 0.04f, 0.02f, 0.03f, 0.02f, 0.05f;
  EXPECT_NEAR(rect.footprint_radius(), std::hypot(0.03f, 0.02f), 1e-6f);
  EXPECT_THROW(Segment{}.footprint_radius(), Error);

  Segment wide = segment_at(-1, -2, -3);
  wide.points(1, 0) += 0.1f;  // the target segment is 12 cm wide
  Alignment al;
  al.matches = {{0, 0}};
  const SceneGraph g = build_scene_graph({segment_at(1, 2, 3)}, {wide}, al);
  ASSERT_EQ(g.radius.size(), 1u);
  EXPECT_NEAR(g.radius[0], 0.01f, 1e-6f);
}

// A box 0.06 x 0.06 x 0.08 at (0.1, 0.2) seen from one side: its top face (fully visible) and
// the +x side face only. The centroid leans towards the seen side; the top band does not.
TEST(SceneGraph, TopPositionIgnoresWhichSidesAreSeen) {
  Segment s;
  std::vector<Vec3> pts;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      const float u = -0.03f + 0.006f * i, v = -0.03f + 0.006f * j;
      pts.emplace_back(0.1f + u, 0.2f + v, 0.08f);                            // top face
      pts.emplace_back(0.13f, 0.2f + v, 0.08f * static_cast<float>(i) / 11);  // +x side
    }
  s.points.resize(static_cast<Index>(pts.size()), 3);
  for (std::size_t k = 0; k < pts.size(); ++k) s.points.row(static_cast<Index>(k)) = pts[k];
  s.rgb = Mat::Zero(s.points.rows(), 3);
  EXPECT_GT(s.centroid().x() - 0.1f, 0.01f);  // biased by the side face
  const Vec3 top = s.top_centroid(0.005);
  EXPECT_NEAR(top.x(), 0.1f, 1e-4f);
  EXPECT_NEAR(top.y(), 0.2f, 1e-4f);
  EXPECT_FLOAT_EQ(top.z(), s.centroid().z());  // z stays the centroid's

  Alignment al;
  al.matches = {{0, 0}};
  NodePosition pos;
  pos.kind = NodePosition::Kind::kTop;
  pos.top_band = 0.005;
  const SceneGraph g = build_scene_graph({s}, {s}, al, pos);
  EXPECT_NEAR(g.nodes(0, 0), 0.1f, 1e-4f);
  EXPECT_NEAR(g.nodes(0, 3), 0.1f, 1e-4f);
  EXPECT_NEAR(build_scene_graph({s}, {s}, al).nodes(0, 0), s.centroid().x(), 1e-6f);
  EXPECT_NE(error_of([&] { s.top_centroid(-1); }).find("band"), std::string::npos);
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
