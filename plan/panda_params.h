#pragma once
// The settings of the `panda` executor (plan/panda_executor.h), read from a plan config's
// `panda` section: the robot's base pose, the IK, grasp and MPPI settings (each read by its own
// struct), and the motion's heights, tolerances and cost weights.
#include <vector>

#include "core/config.h"
#include "plan/grasp.h"
#include "plan/mppi.h"
#include "sim/panda_ik.h"
#include "sim/panda_kinematics.h"
#include "sim/table.h"
#include "sim/world.h"

namespace nerp::plan {

struct PandaExecutorParams {
  // The base pose in the table frame. Used as given when base_beside_table is false; otherwise
  // every execute stands the base beside that world's table (robot_for), since tables vary.
  sim::PandaConfig robot;
  bool base_beside_table = true;  // from_config: false when robot.base_x/base_y/base_yaw_deg set
  // Metres outside the middle of the table's long -y (or -x) edge. 0.2: top-down grasps right at
  // the near edge need that much room; closer, IK finds no top-down pose for many of them
  // (README, "The Panda executor, measured").
  double base_offset = 0.2;
  sim::IkOptions ik;
  GraspParams grasp;
  MppiParams mppi;                    // D = 7
  double approach_height = 0.1;       // pre-grasp / pre-place TCP this far above the grasp / place
  double lift_height = 0.15;          // carry the object with its bottom this high above the table
  double waypoint_tolerance = 0.005;  // metres: MPPI reached a waypoint (TCP position)
  int max_control_steps = 400;        // per motion segment; more = "timeout"
  double arm_clearance = 0.01;        // arm closer than this to the scene costs / fails
  // Metres the hand may press into the object being grasped, on the way down and back up,
  // before it counts as a collision. The grasp's width comes from a partial cloud, so the hidden
  // side can stick out a few mm past an open finger; a real hand nudges the object, the
  // kinematic one passes through it. 0 = any contact fails.
  double grasp_contact_depth = 0.005;
  double collision_threshold = 0.5;  // u_ξ probability above which the held object collides
  double collision_margin = 0.02;    // bounding spheres farther apart skip the net
  int max_placements = 8;            // placement points tried, lowest cost first
  // Reachable grasps (each candidate and its half turn count apart) tried for the placements
  // before the executor gives up with "no ik": each costs IK for every placement point.
  int max_grasp_plans = 3;
  // Radians the held object may turn about the vertical at the place, tried in this order at
  // each placement point (plan/panda_plans.h Placements); config key place_yaws_deg. {0}: the
  // object keeps the pick's yaw.
  std::vector<double> place_yaws{0.0};
  // The executor remembers how far it has turned each object from where the episode found it and,
  // at every place, tries first the yaws of place_yaws that bring that turn nearest to zero
  // (stable in the listed order otherwise): the planner's view registration estimates a
  // translation only, so an object left turned is misjudged by millimetres at its goal
  // (docs/design.md §9). Config key undo_turns.
  bool undo_turns = false;
  bool record_frames = false;  // keep the joint trajectory of every execute (pictures)
  // The grasp: rigid (false; the held object moves with the hand) or physical (sim::World::grip:
  // force-limited fingers, friction, the object dynamic; it can slip, "drop"). Config keys
  // physical_grasp and grip.* (sim::GripParams::from_config).
  bool physical_grasp = false;
  sim::GripParams grip;
  double max_slip = 0.02;  // metres the held object may move in the hand before it is dropped
  // The place descent stops at the held object's first contact (a neighbour or the table) and
  // the hand releases it there, from its last contact-free pose, as a robot that senses contact
  // (the Franka's external-force estimate) would; where it comes to rest is judged as any
  // placement. false: that contact is a collision and the object drops.
  bool guarded_place = false;
  // MPPI task cost per rollout state (plan/panda_segment_cost.h): goal_weight * ||q - q*||^2,
  // clearance_weight * (arm_clearance - d)^2 while the arm is within arm_clearance of the scene,
  // contact_cost per state in contact (arm, or held object below the table top), net_cost per
  // (state, other object) pair with u_xi probability above collision_threshold.
  double goal_weight = 10;
  double clearance_weight = 1e4;
  double contact_cost = 1e3;
  double net_cost = 1e3;
  int net_time_stride = 4;  // u_xi at rollout time steps 1, every stride-th, and the last
  // u_xi pairs scored per MPPI iteration at most (the deepest bounding-sphere overlaps; the
  // rest count as free), so that one iteration's net time is bounded; 0 = no limit.
  int max_net_pairs = 256;
  int cloud_points = 256;  // clouds thinned to this (0: the model's input_points, else all)
  double finish_joint_tolerance = 0.05;  // rad: MPPI hands over to interpolation to q*
  double line_step = 0.01;               // metres between tracked points of vertical segments
  double settle_drop = 0.002;            // release this high above the resting height (as teleport)
  double max_rest_height = 0.005;        // as TeleportParams: higher = resting on another object

  // The base pose execute() uses on `table`: robot as given, or beside the table.
  sim::PandaConfig robot_for(const sim::TableSpec& table) const;

  // Keys as the fields plus place_yaws_deg, physical_grasp, grip.*, robot.{base_x, base_y,
  // base_yaw_deg, base_offset}, and the sections
  // ik.* (sim::IkOptions::from_config), grasp.* (GraspParams::from_config), mppi.*
  // (MppiParams::from_config). Throws nerp::Error naming the file and key.
  // Ranges are those of from_config (one table in panda_params.cpp); the executor's
  // constructor calls this, so params built in code meet the same checks as a config's.
  static PandaExecutorParams from_config(const Config& section);
  void validate(const std::string& prefix = "panda.") const;  // throws nerp::Error naming it
};

}  // namespace nerp::plan
