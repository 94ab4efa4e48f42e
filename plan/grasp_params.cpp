#include "plan/grasp_params.h"

#include "core/field_check.h"
#include "sim/panda_kinematics.h"

namespace nerp::plan {

GraspParams GraspParams::from_config(const Config& s, const GraspParams& defaults) {
  GraspParams g = defaults;
  // In the fields' order: dump() lists the defaults it fell back to in the order they were read.
  g.max_opening = s.get_double("max_opening", g.max_opening);
  g.finger_width = s.get_double("finger_width", g.finger_width);
  g.finger_depth = s.get_double("finger_depth", g.finger_depth);
  g.finger_length = s.get_double("finger_length", g.finger_length);
  g.margin = s.get_double("margin", g.margin);
  g.min_margin = s.get_double("min_margin", g.min_margin);
  g.obstacle_margin = s.get_double("obstacle_margin", g.obstacle_margin);
  g.depth_fraction = s.get_double("depth_fraction", g.depth_fraction);
  g.below_widest = s.get_bool("below_widest", g.below_widest);
  g.table_clearance = s.get_double("table_clearance", g.table_clearance);
  g.min_grip_depth = s.get_double("min_grip_depth", g.min_grip_depth);
  g.num_yaws = s.get_int("num_yaws", g.num_yaws);
  g.num_offsets = s.get_int("num_offsets", g.num_offsets);
  g.offset_step = s.get_double("offset_step", g.offset_step);
  g.palm_width = s.get_double("palm_width", g.palm_width);
  g.palm_depth = s.get_double("palm_depth", g.palm_depth);
  g.min_band_points = s.get_int("min_band_points", g.min_band_points);
  g.centre_weight = s.get_double("centre_weight", g.centre_weight);
  g.clearance_weight = s.get_double("clearance_weight", g.clearance_weight);
  g.clearance_cap = s.get_double("clearance_cap", g.clearance_cap);
  g.rim_grasps = s.get_bool("rim_grasps", g.rim_grasps);
  g.rim_band = s.get_double("rim_band", g.rim_band);
  g.max_rim_width = s.get_double("max_rim_width", g.max_rim_width);
  g.rim_grip_depth = s.get_double("rim_grip_depth", g.rim_grip_depth);
  g.num_rim_rays = s.get_int("num_rim_rays", g.num_rim_rays);
  g.rim_penalty = s.get_double("rim_penalty", g.rim_penalty);
  g.validate(s.file() + ": " + (s.path().empty() ? "" : s.path() + "."));
  return g;
}

void GraspParams::validate(const std::string& prefix) const {
  auto check = [&](bool ok, const char* name, double v, const char* expected) {
    require_field(ok, prefix, name, v, expected);
  };
  // Lengths are metres, at most 1 (a tabletop gripper); every check fails on NaN.
  auto positive = [&](double v, const char* name) {
    check(v > 0 && v <= 1, name, v, "a length in (0, 1] metres");
  };
  auto length = [&](double v, const char* name) {
    check(v >= 0 && v <= 1, name, v, "a length in [0, 1] metres");
  };
  auto weight = [&](double v, const char* name) {
    check(v >= 0 && v <= 1e6, name, v, "a weight in [0, 1e6]");
  };
  auto count = [&](int v, const char* name, int lo, int hi, const char* expected) {
    check(v >= lo && v <= hi, name, v, expected);
  };
  check(max_opening > 0 && max_opening <= sim::kPandaMaxOpening, "max_opening", max_opening,
        "a length in (0, 0.08] metres (the Panda hand's stroke)");
  positive(finger_width, "finger_width");
  positive(finger_depth, "finger_depth");
  positive(finger_length, "finger_length");
  length(margin, "margin");
  length(min_margin, "min_margin");
  length(obstacle_margin, "obstacle_margin");
  check(depth_fraction > 0 && depth_fraction <= 1, "depth_fraction", depth_fraction,
        "a fraction in (0, 1]");
  length(table_clearance, "table_clearance");
  length(min_grip_depth, "min_grip_depth");
  count(num_yaws, "num_yaws", 2, 360, "an integer in [2, 360]");
  count(num_offsets, "num_offsets", 0, 50, "an integer in [0, 50]");
  positive(offset_step, "offset_step");
  length(palm_width, "palm_width");
  length(palm_depth, "palm_depth");
  count(min_band_points, "min_band_points", 1, 100000, "an integer in [1, 100000]");
  weight(centre_weight, "centre_weight");
  weight(clearance_weight, "clearance_weight");
  length(clearance_cap, "clearance_cap");
  positive(rim_band, "rim_band");
  positive(max_rim_width, "max_rim_width");
  positive(rim_grip_depth, "rim_grip_depth");
  count(num_rim_rays, "num_rim_rays", 1, 360, "an integer in [1, 360]");
  weight(rim_penalty, "rim_penalty");
}

}  // namespace nerp::plan
