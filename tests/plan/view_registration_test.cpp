#include "plan/view_registration.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "graph/segmentation.h"
#include "plan/perception.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

ViewGeometry test_geometry(const Eigen::Isometry3d& pose = test::test_camera()) {
  return {test::test_view().camera.scaled(test::test_view().render_scale), pose};
}

// Nearer the table than test::test_camera(), so that its right image border crosses the table.
Eigen::Isometry3d near_camera() {
  return sim::RayCastCamera::look_at({-0.1, -0.5, 0.45}, {-0.05, 0.0, 0.0});
}

// Image column of a table-frame point in the test camera.
double column_of(const ViewGeometry& g, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = g.pose.inverse(Eigen::Isometry) * p;
  return g.camera.fx * c.x() / c.z() + g.camera.cx;
}

// The x (on the line y = y0) where the test camera's right image border crosses the table at
// height z: an object centred there is cut in half by the border.
double border_x(double y0, double z) {
  const ViewGeometry g = test_geometry(near_camera());
  double lo = 0, hi = 2;  // column_of grows with x here (the camera looks along +y)
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (column_of(g, {mid, y0, z}) < g.camera.width - 0.5 ? lo : hi) = mid;
  }
  return lo;
}

struct Views {
  Eigen::Isometry3d pose;
  graph::ObservedCloud now, target;
  std::vector<graph::Segment> now_segments, target_segments;
};

Views render(const sim::SceneSpec& scene, const Eigen::Isometry3d& pose = test::test_camera()) {
  Views v;
  v.pose = pose;
  v.now = render_view(sim::build_world(scene, scene.initial), pose, test::test_view(), nullptr);
  v.target = render_view(sim::build_world(scene, scene.target), pose, test::test_view(), nullptr);
  graph::SegmentationParams oracle;
  oracle.method = graph::SegmentationMethod::kOracle;
  v.now_segments = graph::segment(v.now, oracle);
  v.target_segments = graph::segment(v.target, oracle);
  return v;
}

int segment_of(const std::vector<graph::Segment>& s, int instance) {
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i].instance_id == instance) return static_cast<int>(i);
  return -1;
}

RegistrationParams on() {
  RegistrationParams p;
  p.enabled = true;
  return p;
}

// Registers object 0 (instance id 1) of the scene; returns the registration and the naive
// top-centroid translation.
std::pair<Registration, Vec3> register_object0(const Views& v) {
  const int a = segment_of(v.now_segments, 1), b = segment_of(v.target_segments, 1);
  EXPECT_GE(a, 0);
  EXPECT_GE(b, 0);
  const graph::Segment& sa = v.now_segments[static_cast<std::size_t>(a)];
  const graph::Segment& sb = v.target_segments[static_cast<std::size_t>(b)];
  const Vec3 naive = sb.top_centroid(0.01) - sa.top_centroid(0.01);
  const LabelImage now = make_label_image(v.now, v.now_segments, test_geometry(v.pose));
  const LabelImage target = make_label_image(v.target, v.target_segments, test_geometry(v.pose));
  return {register_translation(now, a, sa.points, target, b, sb.points, naive, on()), naive};
}

TEST(ViewRegistration, LabelImagePutsEveryPointBackOnItsPixel) {
  const sim::SceneSpec scene = test::make_scene({{0.0, 0.0, 0.0}}, {{0.1, 0.05, 0.0}});
  const Views v = render(scene);
  const LabelImage img = make_label_image(v.now, v.now_segments, test_geometry());
  int filled = 0, labelled = 0;
  for (std::size_t i = 0; i < img.depth.size(); ++i) {
    filled += img.depth[i] > 0;
    labelled += img.label[i] >= 0;
  }
  EXPECT_EQ(filled, v.now.size());  // one point per pixel, none lost to rounding
  EXPECT_EQ(labelled, v.now_segments[0].size());
}

TEST(ViewRegistration, SameViewRegistersToZero) {
  const sim::SceneSpec scene = test::make_scene({{0.0, 0.0, 0.0}}, {{0.0, 0.0, 0.0}});
  const Views v = render(scene);
  const auto [r, naive] = register_object0(v);
  EXPECT_TRUE(r.refined);
  EXPECT_LT(r.delta.head<2>().norm(), 1e-6f);
  EXPECT_EQ(r.cost, 0.0);  // every point consistent with the other view
}

// The target is cut in half by the image border: its visible top is shifted towards the image,
// so the naive translation falls short by centimetres; the registration finds the true one.
TEST(ViewRegistration, RemovesTheBiasOfAnObjectCutByTheImageBorder) {
  const double y0 = 0.0, xb = border_x(y0, 0.08);
  ASSERT_LT(xb, 0.34) << "the border must cross the table (0.8 x 0.6) for this test";
  const sim::SceneSpec scene = test::make_scene({{-0.1, 0.0, 0.2}}, {{xb, y0, 0.2}});
  const Views v = render(scene, near_camera());
  const auto [r, naive] = register_object0(v);
  const Vec3 truth(static_cast<float>(xb + 0.1), static_cast<float>(y0), 0.0f);
  const float naive_error = (naive - truth).head<2>().norm();
  const float error = (r.delta - truth).head<2>().norm();
  EXPECT_GT(naive_error, 0.015f) << "the border must bias the naive translation for this test";
  EXPECT_TRUE(r.refined);
  EXPECT_LT(error, 0.003f) << "registered " << r.delta.transpose() << ", true " << truth.transpose()
                           << ", naive " << naive.transpose();
  EXPECT_LT(r.cost, r.cost0);
}

// A taller box right in front of the target hides its lower part in the target view: the
// hidden points must not vote, so the registration stays within 3 mm of the truth and no
// worse than the top-centroid translation.
TEST(ViewRegistration, RemovesTheBiasOfAnOccludedTarget) {
  sim::SceneSpec scene = test::make_scene({{-0.2, 0.15, 0.0}, {0.3, -0.25, 0.0}},
                                          {{0.1, 0.05, 0.0}, {0.1, -0.035, 0.0}});
  // Object 1: a wide, tall wall between the camera (at y = -0.55) and object 0's target.
  scene.shapes[1] = sim::make_shape(sim::ShapeFamily::kBox, {0.2, 0.03, 0.12}, {0.2f, 0.2f, 0.9f});
  const Views v = render(scene);
  const auto [r, naive] = register_object0(v);
  const Vec3 truth(0.3f, -0.1f, 0.0f);
  EXPECT_TRUE(r.refined);
  EXPECT_LT((r.delta - truth).head<2>().norm(), 0.003f)
      << "registered " << r.delta.transpose() << ", naive " << naive.transpose();
  EXPECT_LE((r.delta - truth).head<2>().norm(), (naive - truth).head<2>().norm());
}

TEST(ViewRegistration, TooFewPointsSeenKeepsTheNaiveTranslation) {
  const sim::SceneSpec scene = test::make_scene({{0.0, 0.0, 0.0}}, {{0.1, 0.05, 0.0}});
  const Views v = render(scene);
  RegistrationParams p = on();
  p.min_votes = 100000;
  const LabelImage now = make_label_image(v.now, v.now_segments, test_geometry());
  const LabelImage target = make_label_image(v.target, v.target_segments, test_geometry());
  const Vec3 d0(0.2f, -0.1f, 0.0f);
  const Registration r = register_translation(now, 0, v.now_segments[0].points, target, 0,
                                              v.target_segments[0].points, d0, p);
  EXPECT_FALSE(r.refined);
  EXPECT_EQ(r.delta, d0);
}

TEST(ViewRegistration, PerceptionMovesTheTargetNodeByTheRegisteredTranslation) {
  const double y0 = 0.0, xb = border_x(y0, 0.08);
  const sim::SceneSpec scene = test::make_scene({{-0.1, 0.0, 0.2}}, {{xb, y0, 0.2}});
  const Views v = render(scene, near_camera());
  PerceptionParams p;
  p.node_position.kind = graph::NodePosition::Kind::kTop;
  const ViewGeometry g = test_geometry(near_camera());
  const Perceived plain = perceive(v.now, perceive_target(v.target, p, &g), p, &g);
  EXPECT_TRUE(plain.registration.empty());  // off by default
  p.registration.enabled = true;
  const Perceived refined = perceive(v.now, perceive_target(v.target, p, &g), p, &g);
  ASSERT_EQ(refined.num_nodes(), 1);
  ASSERT_EQ(refined.registration.size(), 1u);
  const Vec3 truth(static_cast<float>(xb + 0.1), static_cast<float>(y0), 0.0f);
  const Vec3 moved =
      (refined.graph.nodes.block<1, 3>(0, 3) - refined.graph.nodes.block<1, 3>(0, 0)).transpose();
  EXPECT_LT((moved - truth).head<2>().norm(), 0.003f);
  // p_t is untouched; without a current view's geometry nothing is registered.
  EXPECT_EQ((refined.graph.nodes.block<1, 3>(0, 0) - plain.graph.nodes.block<1, 3>(0, 0)).norm(),
            0.0f);
  EXPECT_TRUE(perceive(v.now, perceive_target(v.target, p, &g), p).registration.empty());
}

TEST(ViewRegistration, ConfigKeysAndBadValues) {
  const Config c = Config::parse("enabled: true\nwindow: 0.03\nmax_points: 50\n", "reg.yaml");
  const RegistrationParams p = RegistrationParams::from_config(c);
  EXPECT_TRUE(p.enabled);
  EXPECT_DOUBLE_EQ(p.window, 0.03);
  EXPECT_EQ(p.max_points, 50);
  try {
    RegistrationParams::from_config(Config::parse("depth_tolerance: -1\n", "reg.yaml"));
    FAIL() << "a negative depth tolerance must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("depth_tolerance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reg.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nerp::plan
