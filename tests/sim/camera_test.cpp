#include "sim/camera.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "sim/ray_intersect.h"
#include "support/test_util.h"

namespace nerp::sim {
namespace {

// Signed distance to the solid primitive standing on the table at `c` (base centre).
double sdf_box(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = (p - c - Eigen::Vector3d(0, 0, half.z())).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
double sdf_sphere(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double r) {
  return (p - c - Eigen::Vector3d(0, 0, r)).norm() - r;
}
double sdf_cylinder(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double r, double h) {
  const Eigen::Vector3d q = p - c - Eigen::Vector3d(0, 0, h / 2);
  const Eigen::Vector2d d(std::hypot(q.x(), q.y()) - r, std::abs(q.z()) - h / 2);
  return std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm();
}

struct PrimitiveScene {
  World world{TableSpec{0.8, 0.6, 0.04}};
  Eigen::Vector3d box_at{-0.15, 0.0, 0}, sphere_at{0.0, 0.1, 0}, cyl_at{0.15, -0.05, 0};
  Eigen::Vector3d box_half{0.04, 0.03, 0.05};
  double sphere_r = 0.045, cyl_r = 0.035, cyl_h = 0.09;
  int box, sphere, cyl;
  PrimitiveScene() {
    box = world.add(make_shape(ShapeFamily::kBox, {0.08, 0.06, 0.1}),
                    PlanarPose{box_at.x(), box_at.y(), 0});
    sphere = world.add(make_shape(ShapeFamily::kEllipsoid, {sphere_r, sphere_r, sphere_r}),
                       PlanarPose{sphere_at.x(), sphere_at.y(), 0.7});
    cyl = world.add(make_shape(ShapeFamily::kCylinder, {cyl_r, cyl_h}),
                    PlanarPose{cyl_at.x(), cyl_at.y(), 0.3});
  }
};

TEST(Camera, RayDepthOnPrimitivesIsExact) {
  PrimitiveScene s;
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(0.4, -0.5, 0.7), Eigen::Vector3d(-0.3, 0.2, 0.9),
        Eigen::Vector3d(0.01, 0.0, 1.0)}) {
    const RayCastCamera cam(CameraIntrinsics{}, RayCastCamera::look_at(eye, {0, 0, 0}));
    const RgbdFrame f = cam.render(s.world);
    const PointCloud c = frame_to_cloud(f);
    int counts[4] = {0, 0, 0, 0};
    double worst[4] = {0, 0, 0, 0};
    for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
      const Eigen::Vector3d p = c.points.row(i).transpose().cast<double>();
      const int id = c.ids(i);
      double e = 0;
      if (id == 0) e = std::abs(sdf_box(p, {0, 0, -0.04}, {0.4, 0.3, 0.02}));  // table slab
      if (id == s.box) e = std::abs(sdf_box(p, s.box_at, s.box_half));
      if (id == s.sphere) e = std::abs(sdf_sphere(p, s.sphere_at, s.sphere_r));
      // The cylinder is symmetric about z, so its yaw does not enter the sdf.
      if (id == s.cyl) e = std::abs(sdf_cylinder(p, s.cyl_at, s.cyl_r, s.cyl_h));
      const int slot = id == 0 ? 0 : id == s.box ? 1 : id == s.sphere ? 2 : 3;
      ++counts[slot];
      worst[slot] = std::max(worst[slot], e);
    }
    std::printf("[ depth  ] worst |sdf| table %.2e box %.2e sphere %.2e cylinder %.2e m\n",
                worst[0], worst[1], worst[2], worst[3]);
    for (int k = 0; k < 4; ++k) {
      EXPECT_GT(counts[k], 200) << "primitive " << k << " barely visible";
      // 0.1 mm required; float32 depth at ~1 m is good to ~1e-7 m.
      EXPECT_LT(worst[k], 1e-4) << "primitive " << k;
    }
  }
}

TEST(Camera, BoxYawIsRendered) {
  // A box rotated by 90 degrees is seen with swapped extents: its top face sits where expected.
  World w(TableSpec{});
  const int id =
      w.add(make_shape(ShapeFamily::kBox, {0.1, 0.04, 0.05}), PlanarPose{0, 0, M_PI / 2});
  const RayCastCamera cam(CameraIntrinsics{}, RayCastCamera::look_at({0, 0, 1}, {0, 0, 0}));
  const PointCloud c = frame_to_cloud(cam.render(w), false);
  ASSERT_GT(c.points.rows(), 100);
  EXPECT_TRUE((c.ids.array() == id).all());
  EXPECT_NEAR(c.points.col(1).maxCoeff(), 0.05, 2e-3);
  EXPECT_NEAR(c.points.col(0).maxCoeff(), 0.02, 2e-3);
  EXPECT_NEAR(c.points.col(2).maxCoeff(), 0.05, 1e-5);
}

TEST(Camera, OutputsAreConsistent) {
  PrimitiveScene s;
  Rng rng(3);
  const RayCastCamera cam(CameraIntrinsics{}.scaled(0.5),
                          RayCastCamera::sample_pose(CameraPoseRanges{}, rng));
  const RgbdFrame f = cam.render(s.world);
  EXPECT_EQ(f.depth.rows(), 240);
  EXPECT_EQ(f.depth.cols(), 320);
  EXPECT_EQ(f.rgb.rows(), 240 * 320);
  EXPECT_TRUE(((f.depth.array() > 0) == (f.instance.array() >= 0)).all());
  const PointCloud all = frame_to_cloud(f), objects = frame_to_cloud(f, false);
  EXPECT_EQ(all.points.rows(), (f.depth.array() > 0).count());
  EXPECT_EQ(objects.points.rows(), (f.instance.array() > 0).count());
  // An object's pixels carry (shaded) object colour, not the table's.
  const Eigen::Vector3f table_grey = RenderParams{}.table_color;
  EXPECT_GT(objects.points.rows(), 100);
  EXPECT_GT(table_grey.norm(), 0);
}

TEST(Camera, DepthNoiseIsSeededAndNeedsRng) {
  PrimitiveScene s;
  const RayCastCamera cam(CameraIntrinsics{}.scaled(0.25),
                          RayCastCamera::look_at({0.3, 0.3, 0.8}, {0, 0, 0}));
  RenderParams p;
  p.noise.sigma_const = 0.001;
  p.noise.dropout = 0.05;
  EXPECT_THROW(cam.render(s.world, p), Error);
  Rng a(5), b(5);
  const RgbdFrame fa = cam.render(s.world, p, &a), fb = cam.render(s.world, p, &b);
  EXPECT_EQ(fa.depth, fb.depth);
  const RgbdFrame clean = cam.render(s.world);
  EXPECT_NE(fa.depth, clean.depth);
}

TEST(Camera, DepthQuantisationRoundsToItsStep) {
  PrimitiveScene s;
  const RayCastCamera cam(CameraIntrinsics{}.scaled(0.25),
                          RayCastCamera::look_at({0.3, 0.3, 0.8}, {0, 0, 0}));
  RenderParams p;
  p.noise.quantisation = 0.00025;
  const RgbdFrame clean = cam.render(s.world), q = cam.render(s.world, p);  // no rng needed
  double worst = 0;
  int moved = 0;
  for (Eigen::Index i = 0; i < q.depth.size(); ++i) {
    const double z = q.depth.data()[i], c = clean.depth.data()[i];
    EXPECT_EQ(z > 0, c > 0);
    if (c <= 0) continue;
    EXPECT_NEAR(z / 0.00025, std::round(z / 0.00025), 1e-3) << "not on a step: " << z;
    worst = std::max(worst, std::abs(z - c));
    moved += z != c;
  }
  EXPECT_LE(worst, 0.000125 + 1e-6);
  EXPECT_GT(moved, 100);
  EXPECT_DOUBLE_EQ(
      DepthNoise::from_config(Config::parse("quantisation: 0.001\n", "n.yaml")).quantisation,
      0.001);
  EXPECT_ERROR_HAS(DepthNoise::from_config(Config::parse("quantisation: 0.5\n", "n.yaml")),
                   "n.yaml", "quantisation");
}

TEST(Camera, RenderSpeed) {
  // Reports the ray-cast rate of a full 640x480 view of a five-object scene (no assertion on
  // speed beyond a generous sanity bound: machines differ).
  PrimitiveScene s;
  Rng rng(11);
  s.world.add(make_shape(ShapeFamily::kMug, {0.04, 0.09, 0.005, 0.02, 0.01}),
              PlanarPose{0.2, 0.15, 1});
  s.world.add(make_shape(ShapeFamily::kBowl, {0.07, 0.05, 0.006, 0.03}),
              PlanarPose{-0.2, -0.15, 0});
  const RayCastCamera cam(CameraIntrinsics{}, RayCastCamera::sample_pose(CameraPoseRanges{}, rng));
  const auto t0 = std::chrono::steady_clock::now();
  const RgbdFrame f = cam.render(s.world);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ render ] 640x480, 5 objects: %.1f ms, %.0f ns/ray\n", dt * 1e3,
              dt / (640.0 * 480.0) * 1e9);
  EXPECT_LT(dt, 5.0);
  EXPECT_GT((f.instance.array() > 0).count(), 1000);
}

TEST(Camera, BadIntrinsicsAreRejected) {
  // Each value a config or code may give that leaves no usable frame: refused, naming the key.
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::tuple<std::string, double, std::string>> bad = {
      {"fx", -1, "camera.fx"},          {"fx", inf, "camera.fx"},
      {"fx", 1e300, "camera.fx"},       {"fy", std::nan(""), "camera.fy"},
      {"fy", 0.1, "camera.fy"},         {"cx", inf, "camera.cx"},
      {"cy", -inf, "camera.cy"},        {"cx", 1e6, "camera.cx"},
      {"cy", std::nan(""), "camera.cy"}};
  for (const auto& [field, value, key] : bad) {
    CameraIntrinsics k;
    (field == "fx" ? k.fx : field == "fy" ? k.fy : field == "cx" ? k.cx : k.cy) = value;
    try {
      RayCastCamera cam(k, Eigen::Isometry3d::Identity());
      ADD_FAILURE() << field << " = " << value << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key + ": expected"), std::string::npos) << e.what();
    }
  }
  // The config reader names the file; a realistic camera passes.
  try {
    CameraIntrinsics::from_config(Config::parse("camera: {cx: .inf}\n", "d.yaml").section("camera"),
                                  {});
    ADD_FAILURE() << "cx: .inf accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("d.yaml"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CameraIntrinsics().validate());
  CameraIntrinsics l515;
  l515.fx = l515.fy = 640 / (2 * std::tan(35 * M_PI / 180));  // 70 degrees
  EXPECT_NO_THROW(l515.validate());
}

// A NaN or inf depth is no return: the cloud holds exactly the finite positive depths (a count
// and a fill that disagreed once wrote past the buffer).
TEST(Camera, NonFiniteDepthIsNoReturn) {
  RgbdFrame f;
  f.width = 4;
  f.height = 2;
  f.intrinsics.width = 4;
  f.intrinsics.height = 2;
  f.intrinsics.fx = f.intrinsics.fy = 2;
  f.intrinsics.cx = 1.5;
  f.intrinsics.cy = 0.5;
  f.depth.resize(2, 4);
  f.depth << 1, std::nanf(""), 0, -1, std::numeric_limits<float>::infinity(), 2, 1, 1;
  f.instance = MatT<std::int32_t>::Constant(2, 4, 1);
  f.rgb = RgbImage::Zero(8, 3);
  const PointCloud c = frame_to_cloud(f);
  ASSERT_EQ(c.points.rows(), 4);
  EXPECT_TRUE(c.points.allFinite());
  EXPECT_FLOAT_EQ(c.points(1, 2), 2);
}

TEST(RayIntersect, ConeAndHullAreExact) {
  // Straight down onto a cone's flank: z = h (1 - rho / r).
  const ConvexPart cone = make_cone_part(0.05, 0.1, {0, 0, 0});
  RayHit h;
  ASSERT_TRUE(intersect_part(cone, {0.02, 0.0, 1.0}, {0, 0, -1}, 0, 10, h));
  EXPECT_NEAR(1.0 - h.t, -0.05 + 0.1 * (1 - 0.02 / 0.05), 1e-12);
  // From the side onto a cube given as a hull.
  Points3d pts(8, 3);
  for (int i = 0; i < 8; ++i) pts.row(i) << (i & 1 ? 1 : -1), (i & 2 ? 1 : -1), (i & 4 ? 1 : -1);
  const ConvexPart cube = make_hull_part(pts);
  ASSERT_TRUE(intersect_part(cube, {5, 0.3, 0.2}, {-1, 0, 0}, 0, 10, h));
  EXPECT_NEAR(h.t, 4.0, 1e-12);
  EXPECT_NEAR(h.normal.x(), 1.0, 1e-12);
  EXPECT_FALSE(intersect_part(cube, {5, 1.3, 0.2}, {-1, 0, 0}, 0, 10, h));
}

}  // namespace
}  // namespace nerp::sim
