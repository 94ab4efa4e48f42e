#pragma once
// The settings of the model-free grasp planner (plan/grasp.h; configs: panda.grasp.*): the
// Panda hand's geometry, the candidate search and the score. The ranges are validate()'s, and
// from_config reads through it, so a value means the same from a file and from code.
#include <string>

#include "core/config.h"

namespace nerp::plan {

struct GraspParams {
  double max_opening = 0.08;    // metres: the Panda hand's stroke
  double finger_width = 0.02;   // metres: finger box extent along the closing axis
  double finger_depth = 0.02;   // metres: extent across the closing axis, in the table plane
  double finger_length = 0.05;  // metres: vertical extent, fingertip up
  // Gap left on each side between the object's extent and an open finger (opening = width + 2
  // margin), and the distance a finger's sweep must keep from other objects' points.
  double margin = 0.01;
  // The least gap per side an object too wide for the stroke with `margin` may have: its gap
  // shrinks to what the stroke leaves, down to this (plan/grasp.cpp gap_for). An object a
  // little narrower than the stroke is then taken with less room for the view's errors instead
  // of not at all. min_margin >= margin: the gap is always margin.
  double min_margin = 0.01;
  double obstacle_margin = 0.005;
  double depth_fraction = 0.5;  // fingertips this fraction of the object's height below its top
  // Fingertips also at or below the band's widest section (plan/grasp.cpp widest_section_z): an
  // egg-shaped object gripped above its equator is squeezed out downward by a physical grip
  // (panda.physical_grasp), while a straight-sided one is as wide at every height. Off: the
  // depth_fraction rule alone.
  bool below_widest = false;
  double table_clearance = 0.005;  // metres: lowest fingertip height above the table top
  double min_grip_depth = 0.005;   // metres of object between the fingers, top to fingertip
  int num_yaws = 8;                // closing axes spread over pi (incl. minor and major); >= 2
  int num_offsets = 2;             // sideways shifts per side (0 = centred grasps only)
  double offset_step = 0.01;       // metres between sideways shifts
  // The hand body above the fingers (Franka hand, approximate): its footprint must also stay
  // clear of other objects that reach above the fingers. palm_width 0 disables the test.
  double palm_width = 0.2;    // metres along the closing axis
  double palm_depth = 0.065;  // metres across it
  int min_band_points = 3;    // object points under a finger's band needed to trust a width
  // Score = -width - centre_weight * |centre - footprint centre|
  //         + clearance_weight * min(clearance, clearance_cap).
  double centre_weight = 1.0;
  double clearance_weight = 0.5;
  double clearance_cap = 0.03;
  // Rim grasps of hollow objects (see the header comment); false: ordinary grasps only.
  bool rim_grasps = true;
  double rim_band = 0.01;         // metres below the top that count as the rim
  double max_rim_width = 0.02;    // metres: a thicker "wall" is not a rim
  double rim_grip_depth = 0.015;  // metres: fingertips at most this far below the rim top
  int num_rim_rays = 12;          // radial closing directions around the footprint centre
  double rim_penalty = 1.0;       // score subtracted from a rim grasp (ranks it last)

  // Keys as the fields; an absent key keeps its value in `defaults`. The ranges are validate()'s
  // (one source of truth). Throws nerp::Error "<file>: <section>.<key>: expected ...".
  static GraspParams from_config(const Config& section, const GraspParams& defaults);
  // Throws nerp::Error "<prefix><field>: expected ..., got ..." for a value out of its range.
  void validate(const std::string& prefix = "grasp.") const;
};

}  // namespace nerp::plan
