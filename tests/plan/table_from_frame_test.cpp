// The table estimated from a rendered camera frame (graph/table_estimate.h) against the
// simulator's true table: the "within 1 cm" of the extents, noise-free and with the
// depth noise and quantisation of an L515-like camera (through a frame folder).
#include <gtest/gtest.h>

#include <cmath>

#include "graph/table_estimate.h"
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

}  // namespace
}  // namespace nerp::plan
