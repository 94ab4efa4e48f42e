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
    // With the base's x known too, the table's x follows it: along a short side, or against the
    // way minAreaRect happened to give, when the base says so (the sizes follow their sides).
    for (const Eigen::Vector3d& base_x : {Eigen::Vector3d(0.2, 1, 0.3), Eigen::Vector3d(-1, 0.3, 0),
                                          Eigen::Vector3d(1, -0.2, -0.4)}) {
      const Eigen::Vector3d forward = camera_from_table.linear() * base_x;
      const TableEstimate b = estimate_table(cloud, up, TableEstimateParams{}, forward);
      const Eigen::Vector3d x = table_from_camera.linear() * b.frame_from_table.linear().col(0);
      const Eigen::Vector3d flat(base_x.x(), base_x.y(), 0);
      EXPECT_GT(x.dot(flat.normalized()), std::cos(M_PI / 4)) << base_x.transpose();
      const bool along_y = std::abs(base_x.y()) > std::abs(base_x.x());
      EXPECT_NEAR(b.size_x, along_y ? 0.5 : 0.8, 0.01) << base_x.transpose();
      EXPECT_NEAR(b.size_y, along_y ? 0.8 : 0.5, 0.01) << base_x.transpose();
      EXPECT_LT((b.frame_from_table.translation() - u.frame_from_table.translation()).norm(), 1e-9);
      EXPECT_NEAR(b.frame_from_table.linear().determinant(), 1.0, 1e-9);
    }
    // A base x along the normal says nothing about the sides: the longer side, as without it.
    const TableEstimate n = estimate_table(cloud, up, TableEstimateParams{}, up);
    EXPECT_NEAR(n.size_x, u.size_x, 1e-12);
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

// A segment of the points (x, y, z) in the table's frame.
Segment segment_of(std::initializer_list<Eigen::Vector3f> points) {
  Segment s;
  s.points.resize(static_cast<Index>(points.size()), 3);
  Index i = 0;
  for (const Eigen::Vector3f& p : points) s.points.row(i++) = p.transpose();
  return s;
}

// Where `p` (a point in the input frame) lies in table t's frame.
Eigen::Vector3d in_table(const TableEstimate& t, const Eigen::Vector3d& p) {
  return t.frame_from_table.inverse() * p;
}

TEST(TableEstimate, CoverRestingGrowsTheRectangleUnderObjectsStandingBeyondIt) {
  TableEstimate t;  // 0.6 x 0.4 m, its frame turned and moved in the input frame
  t.frame_from_table = Eigen::Translation3d(0.3, -0.2, 0.9) *
                       Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.1, 0.2, 1).normalized());
  t.size_x = 0.6, t.size_y = 0.4, t.inliers = 1000;
  TableEstimateParams p;  // cover_margin 1 cm, rest_height 2 cm
  const Segment inside = segment_of({{0.1f, 0.1f, 0.0f}, {0.2f, 0.15f, 0.08f}});
  const Segment floating = segment_of({{0.5f, 0.0f, 0.03f}, {0.55f, 0.0f, 0.1f}});
  // Nothing resting beyond the rectangle: the table as it was, bit for bit.
  for (const auto& segments : {std::vector<Segment>{}, std::vector<Segment>{inside, floating}}) {
    const TableEstimate same = cover_resting(t, segments, p);
    EXPECT_EQ(same.frame_from_table.matrix(), t.frame_from_table.matrix());
    EXPECT_EQ(same.size_x, t.size_x);
    EXPECT_EQ(same.size_y, t.size_y);
  }
  // A box standing 5 cm beyond the +x side (its bottom 1 cm up): that side moves to 1 cm past it.
  const Segment beyond = segment_of({{0.30f, -0.05f, 0.01f}, {0.35f, 0.02f, 0.06f}});
  const TableEstimate g = cover_resting(t, {inside, floating, beyond}, p);
  EXPECT_NEAR(g.size_x, 0.66, 1e-6);
  EXPECT_NEAR(g.size_y, 0.4, 1e-9);
  EXPECT_EQ(g.inliers, t.inliers);
  EXPECT_LT((g.frame_from_table.linear() - t.frame_from_table.linear()).norm(), 1e-12);
  const auto old_corner = [&](double sx, double sy) {  // of t's rectangle, in the input frame
    return t.frame_from_table * Eigen::Vector3d(sx * 0.3, sy * 0.2, 0);
  };
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0}) {  // the old rectangle inside the new one
      const Eigen::Vector3d c = in_table(g, old_corner(sx, sy));
      EXPECT_LE(std::abs(c.x()), 0.5 * g.size_x + 1e-9);
      EXPECT_LE(std::abs(c.y()), 0.5 * g.size_y + 1e-9);
      EXPECT_NEAR(c.z(), 0, 1e-9);
    }
  const Eigen::Vector3d far = in_table(g, t.frame_from_table * Eigen::Vector3d(0.35, 0.02, 0));
  EXPECT_NEAR(far.x(), 0.5 * g.size_x - 0.01, 1e-6);  // 1 cm of table beyond the box
  // Objects beyond both y sides: y grows past x, the axes stay.
  const Segment south = segment_of({{0.0f, -0.45f, 0.0f}}),
                north = segment_of({{0.0f, 0.45f, 0.0f}});
  const TableEstimate wide = cover_resting(t, {south, north}, p);
  EXPECT_NEAR(wide.size_x, 0.6, 1e-9);
  EXPECT_NEAR(wide.size_y, 0.92, 1e-6);
  EXPECT_EQ(wide.frame_from_table.linear(), t.frame_from_table.linear());
  TableEstimateParams bad;
  bad.cover_margin = -0.01;
  EXPECT_ERROR_HAS(cover_resting(t, {beyond}, bad), "table.cover_margin");
}

}  // namespace
}  // namespace nerp::graph
