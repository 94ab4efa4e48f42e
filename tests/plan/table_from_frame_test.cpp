// The table estimated from a rendered camera frame (graph/table_estimate.h) against the
// simulator's true table: the "within 1 cm" of the extents, noise-free and with the
// depth noise and quantisation of an L515-like camera (through a frame folder).
#include <gtest/gtest.h>

#include <cmath>

#include "graph/table_estimate.h"
#include "plan/perception.h"
#include "sim/camera.h"
#include "sim/frame_folder.h"
#include "sim/shape.h"
#include "support/test_util.h"

namespace nerp::plan {
namespace {

TEST(TableFromFrame, RenderedTableIsFoundWithinACentimetre) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  sim::World world(table);
  world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.08, 0.06, 0.1}),
            sim::PlanarPose{-0.1, 0.05, 0.3});
  world.add(sim::make_shape(sim::ShapeFamily::kCylinder, {0.04, 0.12}),
            sim::PlanarPose{0.15, -0.1, 0});
  const Eigen::Isometry3d table_from_camera =
      sim::RayCastCamera::look_at({0.55, -0.75, 0.95}, {0, 0, 0});
  const sim::RayCastCamera camera(sim::CameraIntrinsics{}, table_from_camera);
  sim::RenderParams noisy;
  noisy.noise.sigma_const = 0.001;
  noisy.noise.sigma_quad = 0.002;
  Rng noise_rng(4);
  test::ScratchDir dir;
  sim::FrameWriteOptions quantised;  // 0.25 mm steps
  sim::write_frame_folder(dir.file("noisy"), camera.render(world, noisy, &noise_rng), quantised);
  for (const bool with_noise : {false, true}) {
    const sim::RgbdFrame frame =
        with_noise ? sim::read_frame_folder(dir.file("noisy")).to_rgbd() : camera.render(world);
    // The cloud in the camera's own frame: what a camera without a known pose gives.
    sim::RgbdFrame in_camera = frame;
    in_camera.camera_pose = Eigen::Isometry3d::Identity();
    const sim::PointCloud cloud = sim::frame_to_cloud(in_camera);
    const graph::TableEstimate t =
        graph::estimate_table(cloud.points, std::nullopt, graph::TableEstimateParams{});
    EXPECT_NEAR(t.size_x, table.size_x, 0.01) << "noise " << with_noise;
    EXPECT_NEAR(t.size_y, table.size_y, 0.01) << "noise " << with_noise;
    const Eigen::Isometry3d err = table_from_camera * t.frame_from_table;  // est. -> true table
    EXPECT_LT(err.translation().norm(), 0.01) << "noise " << with_noise;
    EXPECT_GT(err.linear().col(2).z(), std::cos(M_PI / 180)) << "noise " << with_noise;
  }
}

// A camera whose image cuts the table (validation problem 152 of the shipped planner lost its
// goal this way): a box stands where the table leaves the image, beyond the plane's inliers.
// Step 5 (table_estimate.cover_objects) grows the table under it, and not past the true table
// by more than cover_margin.
TEST(TableFromFrame, ATableCutByTheImageGrowsUnderTheObjectsStandingAtTheCut) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  sim::World world(table);
  const int box = world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.08, 0.06, 0.1}),
                            sim::PlanarPose{0.3, 0.05, 0});
  const Eigen::Isometry3d table_from_camera =
      sim::RayCastCamera::look_at({-0.2, -0.5, 0.5}, {-0.1, 0.05, 0});
  const sim::RayCastCamera camera(sim::CameraIntrinsics{}, table_from_camera);
  sim::RgbdFrame frame = camera.render(world);
  frame.camera_pose = Eigen::Isometry3d::Identity();  // the cloud in the camera's frame
  const sim::PointCloud cloud = sim::frame_to_cloud(frame);
  graph::ObservedCloud observed;
  observed.points = cloud.points;
  observed.rgb = Mat::Zero(cloud.points.rows(), 3);
  PerceptionParams params;
  const PerceivedTable seen = perceive_table(observed, std::nullopt, params, "test frame");
  // The box's points in the estimated table's frame: its segment (the renderer's ids).
  const auto box_segment = [&](const PerceivedTable& t) {
    std::vector<Eigen::Vector3f> pts;
    for (Index i = 0; i < cloud.points.rows(); ++i)
      if (cloud.ids(i) == box)
        pts.push_back(
            (t.frame_from_table.inverse() * cloud.points.row(i).transpose().cast<double>())
                .cast<float>());
    graph::Segment s;
    s.points.resize(static_cast<Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i)
      s.points.row(static_cast<Index>(i)) = pts[i].transpose();
    return s;
  };
  const auto outside = [](const PerceivedTable& t, const graph::Segment& s) {
    Index n = 0;
    for (Index i = 0; i < s.size(); ++i)
      n += std::abs(s.points(i, 0)) > t.spec.half_x() || std::abs(s.points(i, 1)) > t.spec.half_y();
    return n;
  };
  const graph::Segment before = box_segment(seen);
  ASSERT_GT(before.size(), 200);
  EXPECT_LT(seen.spec.size_x, table.size_x - 0.1);      // the cut: over 10 cm of the table not seen
  EXPECT_GT(outside(seen, before), before.size() / 5);  // and a fifth of the box off the estimate
  PerceivedTable covered = seen;
  params.table_estimate.cover_objects = false;  // step 5 off: the table as the inliers give it
  EXPECT_FALSE(cover_resting_objects(covered, {before}, params));
  params.table_estimate.cover_objects = true;  // the default
  ASSERT_TRUE(cover_resting_objects(covered, {before}, params));
  const graph::Segment after = box_segment(covered);
  EXPECT_EQ(outside(covered, after), 0);
  // The grown table within the true one plus the margin: its corners in the true table's frame.
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d c =
          table_from_camera * covered.frame_from_table *
          Eigen::Vector3d(sx * covered.spec.half_x(), sy * covered.spec.half_y(), 0);
      EXPECT_LE(std::abs(c.x()), table.half_x() + 0.01 + 0.005);
      EXPECT_LE(std::abs(c.y()), table.half_y() + 0.01 + 0.005);
    }
}

}  // namespace
}  // namespace nerp::plan
