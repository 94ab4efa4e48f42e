#include "plan/panda_params.h"

#include <numbers>

namespace nerp::plan {

sim::PandaConfig PandaExecutorParams::robot_for(const sim::TableSpec& table) const {
  if (!base_beside_table) return robot;
  // Beside the middle of a long edge, facing the table: the nearest and farthest points of the
  // top are then as close as they can be, so most of it is reachable from above.
  sim::PandaConfig c;
  if (table.size_x >= table.size_y)
    c.base = Eigen::Translation3d(0, -table.half_y() - base_offset, 0) *
             Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  else
    c.base = Eigen::Translation3d(-table.half_x() - base_offset, 0, 0);
  return c;
}

PandaExecutorParams PandaExecutorParams::from_config(const Config& s) {
  PandaExecutorParams p;
  const Config robot = s.section("robot");
  p.base_offset = robot.get_double("base_offset", p.base_offset, 0.0, 2.0);
  if (robot.has("base_x") || robot.has("base_y") || robot.has("base_yaw_deg")) {
    p.base_beside_table = false;
    const double bx = robot.get_double("base_x", p.robot.base.translation().x(), -10.0, 10.0);
    const double by = robot.get_double("base_y", p.robot.base.translation().y(), -10.0, 10.0);
    const double yaw = robot.get_double("base_yaw_deg", 0.0, -360.0, 360.0);
    p.robot.base = Eigen::Translation3d(bx, by, 0) *
                   Eigen::AngleAxisd(yaw * std::numbers::pi / 180, Eigen::Vector3d::UnitZ());
  }
  p.ik = sim::IkOptions::from_config(s.section("ik"), p.ik);
  p.grasp = GraspParams::from_config(s.section("grasp"), p.grasp);
  p.mppi = MppiParams::from_config(s.section("mppi"), sim::kPandaDof);
  p.approach_height = s.get_double("approach_height", p.approach_height, 0.0, 1.0);
  p.lift_height = s.get_double("lift_height", p.lift_height, 0.0, 1.0);
  p.waypoint_tolerance = s.get_double("waypoint_tolerance", p.waypoint_tolerance, 1e-5, 0.1);
  p.max_control_steps = s.get_int("max_control_steps", p.max_control_steps, 1, 100000);
  p.arm_clearance = s.get_double("arm_clearance", p.arm_clearance, 0.0, 0.2);
  p.grasp_contact_depth = s.get_double("grasp_contact_depth", p.grasp_contact_depth, 0.0, 0.05);
  p.collision_threshold = s.get_double("collision_threshold", p.collision_threshold, 0.0, 1.0);
  p.collision_margin = s.get_double("collision_margin", p.collision_margin, 0.0, 1.0);
  p.max_placements = s.get_int("max_placements", p.max_placements, 1, 4096);
  p.record_frames = s.get_bool("record_frames", p.record_frames);
  p.goal_weight = s.get_double("goal_weight", p.goal_weight, 0.0, 1e9);
  p.clearance_weight = s.get_double("clearance_weight", p.clearance_weight, 0.0, 1e12);
  p.contact_cost = s.get_double("contact_cost", p.contact_cost, 0.0, 1e12);
  p.net_cost = s.get_double("net_cost", p.net_cost, 0.0, 1e12);
  p.net_time_stride = s.get_int("net_time_stride", p.net_time_stride, 1, 1000);
  p.max_net_pairs = s.get_int("max_net_pairs", p.max_net_pairs, 0, 1 << 20);
  p.cloud_points = s.get_int("cloud_points", p.cloud_points, 0, 1 << 20);
  p.finish_joint_tolerance =
      s.get_double("finish_joint_tolerance", p.finish_joint_tolerance, 1e-4, 1.0);
  p.line_step = s.get_double("line_step", p.line_step, 1e-4, 0.1);
  p.settle_drop = s.get_double("settle_drop", p.settle_drop, 0.0, 0.5);
  p.max_rest_height = s.get_double("max_rest_height", p.max_rest_height, 0.0, 1.0);
  return p;
}

}  // namespace nerp::plan
