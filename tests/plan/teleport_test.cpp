#include "plan/teleport_executor.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "plan_test_util.h"
#include "sim/shape_sampler.h"

namespace nerp::plan {
namespace {

struct TwoBoxes {
  sim::SceneSpec scene = test::make_scene({{-0.1, 0, 0.4}, {0.1, 0, 0}}, {{0, 0, 0}, {0, 0, 0}});
  sim::World world = sim::build_world(scene, scene.initial);
};

TEST(Teleport, MovesSettlesAndKeepsYaw) {
  TwoBoxes s;
  TeleportExecutor ex;
  const ExecutionResult r = ex.execute(s.world, {1, Vec3(0.05f, 0.12f, 0.03f)});
  ASSERT_TRUE(r.ok) << r.failure;
  const sim::PlanarPose now = sim::PlanarPose::from_isometry(s.world.pose(1));
  EXPECT_NEAR(now.x, -0.05, 1e-3);
  EXPECT_NEAR(now.y, 0.12, 1e-3);
  EXPECT_NEAR(now.yaw, 0.4, 1e-2);
  EXPECT_NEAR(s.world.pose(1).translation().z(), 0, 1e-3);  // dz ignored: settled on the table
  EXPECT_TRUE(s.world.on_table(1));
}

TEST(Teleport, IntoAnotherObjectFailsAndRestores) {
  TwoBoxes s;
  TeleportExecutor ex;
  const Eigen::Isometry3d before = s.world.pose(1);
  const ExecutionResult r = ex.execute(s.world, {1, Vec3(0.19f, 0.0f, 0.0f)});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, "interpenetrates object 1");
  EXPECT_TRUE(s.world.pose(1).isApprox(before));
}

TEST(Teleport, OffTheTableFailsAndRestores) {
  TwoBoxes s;
  TeleportExecutor ex;
  const Eigen::Isometry3d before = s.world.pose(1);
  const ExecutionResult r =
      ex.execute(s.world, {1, Vec3(-0.3f, 0.0f, 0.0f)});  // x = -0.4: the edge
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, "off the table");
  EXPECT_TRUE(s.world.pose(1).isApprox(before));
  EXPECT_THROW(ex.execute(s.world, {9, Vec3::Zero()}), Error);
}

TEST(Teleport, ConfigKeys) {
  Config c = Config::parse("drop_height: 0.01\nmax_time: 1.5\nmax_rest_height: 0.002\n", "t.yaml");
  const TeleportParams p = TeleportParams::from_config(c);
  EXPECT_DOUBLE_EQ(p.settle.drop_height, 0.01);
  EXPECT_DOUBLE_EQ(p.settle.max_time, 1.5);
  EXPECT_DOUBLE_EQ(p.max_rest_height, 0.002);
  EXPECT_THROW(TeleportParams::from_config(Config::parse("max_time: -1\n", "t.yaml")), Error);
}

}  // namespace
}  // namespace nerp::plan

namespace nerp::plan {
namespace {

TEST(Teleport, SettlingBarelyMovesUprightObjects) {
  // The paper teleports objects to the chosen placement; settling only puts them down. Every
  // training family must land within 1 mm of where it was put, or no planner could reach the
  // 5 mm success radius.
  Rng rng(3);
  for (const sim::ShapeFamily f : sim::FamilySplit{}.train) {
    for (int trial = 0; trial < 3; ++trial) {
      sim::World w(sim::TableSpec{0.8, 0.6, 0.04});
      const int id = w.add(sim::sample_shape(f, rng), sim::PlanarPose{0, 0, rng.uniform(-3, 3)});
      TeleportExecutor ex;
      const ExecutionResult r = ex.execute(w, {id, Vec3(0.1f, -0.05f, 0.0f)});
      ASSERT_TRUE(r.ok) << sim::family_name(f) << ": " << r.failure;
      const Eigen::Vector3d t = w.pose(id).translation();
      std::printf("[ settle ] %-9s drift %.2f mm\n", std::string(sim::family_name(f)).c_str(),
                  1000 * std::hypot(t.x() - 0.1, t.y() + 0.05));
      EXPECT_LT(std::hypot(t.x() - 0.1, t.y() + 0.05), 1e-3) << sim::family_name(f);
    }
  }
}

}  // namespace
}  // namespace nerp::plan
