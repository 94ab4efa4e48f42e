#include "graph/table_estimate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "support/test_util.h"

namespace nerp::graph {
namespace {

// A 0.8 x 0.5 m table top (table frame z = 0, centred) sampled on a grid with Gaussian depth
// noise, two boxes' tops 5-10 cm above it, all moved into a "camera" frame by `camera_from_table`.
MatT<float> table_cloud(const Eigen::Isometry3d& camera_from_table, double noise, Rng& rng) {
  std::vector<Eigen::Vector3d> pts;
  for (double x = -0.4; x <= 0.4 + 1e-9; x += 0.005)
    for (double y = -0.25; y <= 0.25 + 1e-9; y += 0.005) pts.emplace_back(x, y, 0);
  for (double x = -0.1; x <= 0.0; x += 0.005)
    for (double y = 0.0; y <= 0.08; y += 0.005) pts.emplace_back(x, y, 0.1);
  for (double x = 0.2; x <= 0.26; x += 0.005)
    for (double y = -0.2; y <= -0.1; y += 0.005) pts.emplace_back(x, y, 0.05);
  MatT<float> out(static_cast<Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector3d p = pts[i];
    p.z() += noise * rng.normal();
    out.row(static_cast<Index>(i)) = (camera_from_table * p).cast<float>().transpose();
  }
  return out;
}

TEST(TableEstimate, FindsTheRectangleAndAFrameOnTheTable) {
  // Camera 1 m above and 0.6 m to the side of the table, looking down at it.
  Eigen::Isometry3d table_from_camera = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d eye(0.6, -0.3, 1.0), z = (Eigen::Vector3d(0, 0, 0) - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
  table_from_camera.linear() << x, y, z;
  table_from_camera.translation() = eye;
  const Eigen::Isometry3d camera_from_table = table_from_camera.inverse();
  for (double noise : {0.0, 0.002}) {
    Rng rng(3);
    const MatT<float> cloud = table_cloud(camera_from_table, noise, rng);
    const TableEstimate t = estimate_table(cloud, std::nullopt, TableEstimateParams{});
    EXPECT_NEAR(t.size_x, 0.8, 0.01) << noise;
    EXPECT_NEAR(t.size_y, 0.5, 0.01) << noise;
    // The estimated table frame in the true table frame: same plane, same centre, x along a
    // long side (either way round).
    const Eigen::Isometry3d err = table_from_camera * t.frame_from_table;
    EXPECT_LT(err.translation().norm(), 0.01) << noise;
    EXPECT_GT(err.linear().col(2).z(), std::cos(1.0 * M_PI / 180)) << noise;  // normal up
    EXPECT_GT(std::abs(err.linear().col(0).x()), std::cos(1.0 * M_PI / 180)) << noise;
    EXPECT_NEAR(err.linear().determinant(), 1.0, 1e-9);
    // With the up direction known (the base frame's z, here the table's own), the same.
    const Eigen::Vector3d up = camera_from_table.linear() * Eigen::Vector3d::UnitZ();
    const TableEstimate u = estimate_table(cloud, up, TableEstimateParams{});
    EXPECT_NEAR(u.size_x, t.size_x, 1e-6);
    EXPECT_GT(u.frame_from_table.linear().col(2).dot(up), 0.99);
  }
}

TEST(TableEstimate, NoPlaneIsAClearError) {
  Rng rng(1);
  MatT<float> blob(200, 3);
  for (Index i = 0; i < blob.rows(); ++i) blob.row(i) << rng.normal(), rng.normal(), rng.normal();
  EXPECT_ERROR_HAS(estimate_table(blob, std::nullopt, TableEstimateParams{}),
                   "no table plane found");
  EXPECT_ERROR_HAS(estimate_table(MatT<float>(0, 3), std::nullopt, TableEstimateParams{}),
                   "no table plane found");
  TableEstimateParams bad;
  bad.max_tilt_deg = 95;
  EXPECT_ERROR_HAS(estimate_table(blob, std::nullopt, bad), "table.max_tilt_deg");
}

}  // namespace
}  // namespace nerp::graph
