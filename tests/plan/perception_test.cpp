#include "plan/perception.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

// Three objects, each target at another's start (a derangement): the views differ.
struct ThreeObjects {
  sim::SceneSpec scene = test::make_scene({{-0.2, 0.05, 0.3}, {0.0, -0.1, 0.0}, {0.2, 0.1, 1.0}},
                                          {{0.15, -0.12, 0.3}, {-0.2, 0.1, 0.0}, {0.0, 0.12, 1.0}});
  graph::ObservedCloud now, target;
  ThreeObjects() {
    now = render_view(sim::build_world(scene, scene.initial), test::test_camera(),
                      test::test_view(), nullptr);
    target = render_view(sim::build_world(scene, scene.target), test::test_camera(),
                         test::test_view(), nullptr);
  }
};

PerceptionParams params(graph::SegmentationMethod seg, AlignmentMethod align) {
  PerceptionParams p;
  p.segmentation.method = seg;
  p.alignment = align;
  return p;
}

// Node of object k (by node_object), or -1.
int node_of(const Perceived& p, int k) {
  for (int i = 0; i < p.num_nodes(); ++i)
    if (p.node_object[static_cast<std::size_t>(i)] == k) return i;
  return -1;
}

TEST(Perception, OracleAndFeaturesGiveTheSameGraph) {
  ThreeObjects s;
  const Perceived oracle = perceive(
      s.now, s.target, params(graph::SegmentationMethod::kOracle, AlignmentMethod::kOracle));
  const Perceived features = perceive(
      s.now, s.target, params(graph::SegmentationMethod::kPcl, AlignmentMethod::kFeatures));
  ASSERT_EQ(oracle.num_nodes(), 3);
  ASSERT_EQ(features.num_nodes(), 3);
  for (int k = 0; k < 3; ++k) {
    const int a = node_of(oracle, k), b = node_of(features, k);
    ASSERT_GE(a, 0) << "object " << k;
    ASSERT_GE(b, 0) << "object " << k;
    // Same object matched on both sides: p_t and p_T agree up to the pcl crop of the bottom
    // few millimetres (the oracle keeps them).
    const Eigen::RowVectorXf d = oracle.graph.nodes.row(a) - features.graph.nodes.row(b);
    EXPECT_LT(d.cwiseAbs().maxCoeff(), 0.01f) << "object " << k << ": " << d;
    // p_t near the object's true position (x, y) in both: the right objects were paired.
    const sim::PlanarPose& at = s.scene.initial[static_cast<std::size_t>(k)];
    const sim::PlanarPose& goal = s.scene.target[static_cast<std::size_t>(k)];
    EXPECT_LT(std::hypot(oracle.graph.nodes(a, 0) - at.x, oracle.graph.nodes(a, 1) - at.y), 0.03);
    EXPECT_LT(std::hypot(features.graph.nodes(b, 3) - goal.x, features.graph.nodes(b, 4) - goal.y),
              0.03);
    EXPECT_EQ(features.clouds[static_cast<std::size_t>(b)].cols(), 3);
    EXPECT_GT(features.clouds[static_cast<std::size_t>(b)].rows(), 50);
    EXPECT_GT(features.target_clouds[static_cast<std::size_t>(b)].rows(), 50);
  }
  // e = Σ ||p_t - p_T||: about the sum of the true travel distances.
  double travel = 0;
  for (int k = 0; k < 3; ++k)
    travel += std::hypot(s.scene.initial[k].x - s.scene.target[k].x,
                         s.scene.initial[k].y - s.scene.target[k].y);
  EXPECT_NEAR(oracle.error(), travel, 0.03);
  EXPECT_NEAR(features.error(), travel, 0.03);
}

TEST(Perception, SameViewHasZeroError) {
  ThreeObjects s;
  const Perceived p =
      perceive(s.now, s.now, params(graph::SegmentationMethod::kPcl, AlignmentMethod::kFeatures));
  ASSERT_EQ(p.num_nodes(), 3);
  EXPECT_LT(p.error(), 1e-6);
}

TEST(Perception, EmptyTableGivesAnEmptyGraph) {
  sim::SceneSpec empty = test::make_scene({}, {});
  const graph::ObservedCloud v =
      render_view(sim::build_world(empty, {}), test::test_camera(), test::test_view(), nullptr);
  ThreeObjects s;
  for (const auto seg : {graph::SegmentationMethod::kOracle, graph::SegmentationMethod::kPcl}) {
    const Perceived p = perceive(v, s.target, params(seg, AlignmentMethod::kFeatures));
    EXPECT_EQ(p.num_nodes(), 0);
    EXPECT_EQ(p.error(), 0);
  }
}

TEST(Perception, AMissingObjectLeavesItsNodeOut) {
  ThreeObjects s;
  // Object 2 removed from the current scene: two nodes, both still correctly paired.
  sim::SceneSpec two = s.scene;
  two.shapes.pop_back();
  two.initial.pop_back();
  const graph::ObservedCloud now = render_view(sim::build_world(two, two.initial),
                                               test::test_camera(), test::test_view(), nullptr);
  for (const auto align : {AlignmentMethod::kOracle, AlignmentMethod::kFeatures}) {
    const Perceived p = perceive(now, s.target, params(graph::SegmentationMethod::kPcl, align));
    ASSERT_EQ(p.num_nodes(), 2);
    EXPECT_GE(node_of(p, 0), 0);
    EXPECT_GE(node_of(p, 1), 0);
    EXPECT_EQ(p.alignment.unmatched_target.size(), 1u);
  }
}

TEST(Perception, ConfigKeysAndErrors) {
  Config c = Config::parse(
      "segmentation: {method: oracle}\nalignment: oracle\nfeatures: {max_cost: 0.3}\n", "p.yaml");
  const PerceptionParams p = PerceptionParams::from_config(c);
  EXPECT_EQ(p.segmentation.method, graph::SegmentationMethod::kOracle);
  EXPECT_EQ(p.alignment, AlignmentMethod::kOracle);
  EXPECT_DOUBLE_EQ(p.features.max_cost, 0.3);
  EXPECT_NO_THROW(c.check_unknown_keys());
  try {
    PerceptionParams::from_config(Config::parse("alignment: magic\n", "p.yaml"));
    FAIL() << "accepted alignment: magic";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.yaml: alignment"), std::string::npos) << e.what();
  }
  Config t = Config::parse(
      "table: estimated\ntable_estimate: {cover_objects: false, cover_margin: 0.02, rest_height: "
      "0.03, plane_distance: 0.004}\n",
      "t.yaml");
  const PerceptionParams q = PerceptionParams::from_config(t);
  EXPECT_EQ(q.table, TableSource::kEstimated);
  EXPECT_FALSE(q.table_estimate.cover_objects);
  EXPECT_DOUBLE_EQ(q.table_estimate.cover_margin, 0.02);
  EXPECT_DOUBLE_EQ(q.table_estimate.rest_height, 0.03);
  EXPECT_DOUBLE_EQ(q.table_estimate.plane_distance, 0.004);
  EXPECT_NO_THROW(t.check_unknown_keys());
  EXPECT_TRUE(PerceptionParams::from_config(Config::parse("table: estimated\n", "t.yaml"))
                  .table_estimate.cover_objects);  // the default
  for (const char* bad :
       {"table_estimate: {cover_margin: -0.01}\n", "table_estimate: {rest_height: 2}\n",
        "table_estimate: {cover_objects: maybe}\n"}) {
    const std::string key = std::string(bad).substr(17, std::string(bad).find(':', 17) - 17);
    try {
      PerceptionParams::from_config(Config::parse(bad, "t.yaml"));
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("t.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << key << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace nerp::plan
