#include "plan/panda_params.h"

#include <numbers>
#include <variant>

#include "core/error.h"
#include "core/field_check.h"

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

namespace {

using P = PandaExecutorParams;

// The numeric settings with their ranges: the one source of truth for from_config (which reads
// them in this order) and validate().
struct NumericField {
  const char* key;
  std::variant<double P::*, int P::*> member;
  double lo, hi;
};

const NumericField kFields[] = {
    {"approach_height", &P::approach_height, 0.0, 1.0},
    {"lift_height", &P::lift_height, 0.0, 1.0},
    {"waypoint_tolerance", &P::waypoint_tolerance, 1e-5, 0.1},
    {"max_control_steps", &P::max_control_steps, 1, 100000},
    {"arm_clearance", &P::arm_clearance, 0.0, 0.2},
    {"grasp_contact_depth", &P::grasp_contact_depth, 0.0, 0.05},
    {"collision_threshold", &P::collision_threshold, 0.0, 1.0},
    {"collision_margin", &P::collision_margin, 0.0, 1.0},
    {"max_placements", &P::max_placements, 1, 4096},
    {"max_grasp_plans", &P::max_grasp_plans, 1, 256},
    {"goal_weight", &P::goal_weight, 0.0, 1e9},
    {"clearance_weight", &P::clearance_weight, 0.0, 1e12},
    {"contact_cost", &P::contact_cost, 0.0, 1e12},
    {"net_cost", &P::net_cost, 0.0, 1e12},
    {"net_time_stride", &P::net_time_stride, 1, 1000},
    {"max_net_pairs", &P::max_net_pairs, 0, 1 << 20},
    {"cloud_points", &P::cloud_points, 0, 1 << 20},
    {"finish_joint_tolerance", &P::finish_joint_tolerance, 1e-4, 1.0},
    {"line_step", &P::line_step, 1e-4, 0.1},
    {"settle_drop", &P::settle_drop, 0.0, 0.5},
    {"max_rest_height", &P::max_rest_height, 0.0, 1.0},
    {"max_slip", &P::max_slip, 1e-4, 1.0},
};
constexpr double kMaxBaseOffset = 2.0;  // metres beside the table
constexpr double kMaxBaseCoord = 10.0;  // metres from the table's centre
constexpr double kMaxBaseYawDeg = 360.0;
constexpr double kMaxPlaceYawDeg = 180.0;  // a turn either way; more repeats a smaller one
constexpr double kDeg = std::numbers::pi / 180;

double value_of(const P& p, const NumericField& f) {
  return std::visit([&](auto member) { return double(p.*member); }, f.member);
}

void read_field(const Config& s, P& p, const NumericField& f) {
  if (const auto* d = std::get_if<double P::*>(&f.member))
    p.** d = s.get_double(f.key, p.**d, f.lo, f.hi);
  else {
    int P::*i = std::get<int P::*>(f.member);
    p.*i = s.get_int(f.key, p.*i, int(f.lo), int(f.hi));
  }
}

}  // namespace

PandaExecutorParams PandaExecutorParams::from_config(const Config& s) {
  PandaExecutorParams p;
  const Config robot = s.section("robot");
  p.base_offset = robot.get_double("base_offset", p.base_offset, 0.0, kMaxBaseOffset);
  if (robot.has("base_x") || robot.has("base_y") || robot.has("base_yaw_deg")) {
    p.base_beside_table = false;
    const double bx =
        robot.get_double("base_x", p.robot.base.translation().x(), -kMaxBaseCoord, kMaxBaseCoord);
    const double by =
        robot.get_double("base_y", p.robot.base.translation().y(), -kMaxBaseCoord, kMaxBaseCoord);
    const double yaw = robot.get_double("base_yaw_deg", 0.0, -kMaxBaseYawDeg, kMaxBaseYawDeg);
    p.robot.base = Eigen::Translation3d(bx, by, 0) *
                   Eigen::AngleAxisd(yaw * std::numbers::pi / 180, Eigen::Vector3d::UnitZ());
  }
  p.ik = sim::IkOptions::from_config(s.section("ik"), p.ik);
  p.grasp = GraspParams::from_config(s.section("grasp"), p.grasp);
  p.mppi = MppiParams::from_config(s.section("mppi"), sim::kPandaDof);
  for (const NumericField& f : kFields) read_field(s, p, f);
  std::vector<double> yaws_deg;
  for (const double y : p.place_yaws) yaws_deg.push_back(y / kDeg);
  yaws_deg = s.get_double_list("place_yaws_deg", yaws_deg, -kMaxPlaceYawDeg, kMaxPlaceYawDeg);
  NERP_CHECK(!yaws_deg.empty(),
             where(s.file(), s.path().empty() ? "place_yaws_deg" : s.path() + ".place_yaws_deg") +
                 ": expected at least one yaw (degrees; [0] keeps the pick's)");
  p.place_yaws.clear();
  for (const double y : yaws_deg) p.place_yaws.push_back(y * kDeg);
  p.record_frames = s.get_bool("record_frames", p.record_frames);
  p.physical_grasp = s.get_bool("physical_grasp", p.physical_grasp);
  p.guarded_place = s.get_bool("guarded_place", p.guarded_place);
  p.undo_turns = s.get_bool("undo_turns", p.undo_turns);
  p.grip = sim::GripParams::from_config(s.section("grip"), p.grip);
  return p;
}

void PandaExecutorParams::validate(const std::string& prefix) const {
  require_in_range(prefix, "robot.base_offset", base_offset, 0.0, kMaxBaseOffset);
  if (!base_beside_table) {
    const Eigen::Vector3d t = robot.base.translation();
    require_in_range(prefix, "robot.base_x", t.x(), -kMaxBaseCoord, kMaxBaseCoord);
    require_in_range(prefix, "robot.base_y", t.y(), -kMaxBaseCoord, kMaxBaseCoord);
  }
  ik.validate(prefix + "ik.");
  grasp.validate(prefix + "grasp.");
  mppi.validate(sim::kPandaDof);
  for (const NumericField& f : kFields)
    require_in_range(prefix, f.key, value_of(*this, f), f.lo, f.hi);
  grip.validate(prefix + "grip.");
  NERP_CHECK(!place_yaws.empty(), prefix + "place_yaws_deg: expected at least one yaw");
  for (const double y : place_yaws)
    require_in_range(prefix, "place_yaws_deg", y / kDeg, -kMaxPlaceYawDeg, kMaxPlaceYawDeg);
}

}  // namespace nerp::plan
