#include "plan/teleport_executor.h"

#include <string>

#include "core/error.h"
#include "plan/placement_check.h"

namespace nerp::plan {

TeleportParams TeleportParams::from_config(const Config& s) {
  TeleportParams p;
  p.settle.drop_height = s.get_double("drop_height", p.settle.drop_height, 0.0, 1.0);
  p.settle.max_time = s.get_double("max_time", p.settle.max_time, 1e-3, 60.0);
  p.max_rest_height = s.get_double("max_rest_height", p.max_rest_height, 0.0, 1.0);
  return p;
}

ExecutionResult TeleportExecutor::execute(sim::World& world, const ExecutionRequest& request) {
  const int id = request.world_id;
  const Vec3& delta = request.delta;
  NERP_CHECK(world.contains(id), "teleport: no object with World id " + std::to_string(id));
  const Eigen::Isometry3d before = world.pose(id);
  ExecutionResult r;
  auto fail = [&](const std::string& why) {
    world.set_pose(id, before);
    r.ok = false;
    r.failure = why;
    r.mode = FailureMode::kPlacement;
    return r;
  };
  Eigen::Isometry3d placed = before;
  placed.translation().x() += delta.x();
  placed.translation().y() += delta.y();
  world.set_pose(id, placed);
  // Placed into another object: no gripper could put it there, and settling would only push
  // the two apart arbitrarily.
  if (const auto hit = world.colliding_with(id); !hit.empty())
    return fail("interpenetrates object " + std::to_string(hit.front() - 1));
  world.settle(id, params_.settle);
  if (const std::string bad = placement_fault(world, id, params_.max_rest_height, true);
      !bad.empty())
    return fail(bad);
  r.ok = true;
  return r;
}

}  // namespace nerp::plan
