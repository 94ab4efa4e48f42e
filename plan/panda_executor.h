#pragma once
// The `panda` executor (paper I, IV-C): a simulated Franka Panda carries out each planned move.
// From the perceived view only (no mesh): a top-down antipodal grasp of the object's observed
// cloud (plan/grasp.h); IK (sim/panda_ik.h) for the pre-grasp, grasp, pre-place and place
// poses; MPPI (plan/mppi.h) in joint space between them, with costs for reaching the waypoint,
// arm-vs-scene collision (sim/panda_body.h, Bullet), and held-object-vs-other-objects
// collision by the collision net u_ξ on their clouds (bounding spheres first, the net batched
// over the overlapping pairs), plus MPPI's own joint-limit and smoothness terms. The object is
// held rigidly once the fingers close. Placement: among the planner's placement points
// (Decision::placement_points, cost Decision::placement_cost; Algorithm 1 lines 34-38; the
// planned delta alone when there are none) the lowest-cost one with a reachable, collision-free
// path; lower, release (physics settles the object), open, retreat.
//
// Failure modes (ExecutionResult::mode, plan/outcome.h): kNoGrasp (no feasible grasp of the
// cloud), kNoIk (no pre-grasp/grasp or no placement reachable), kCollision (the arm touched the
// scene or the held object hit another object), kTimeout (MPPI did not reach a waypoint in
// max_control_steps), kPlacement (it came to rest interpenetrating, on another object or off
// the table). A collision or timeout while the object is held drops it from its last
// contact-free pose; the mode stays kCollision or kTimeout (there is no drop mode). The
// runner gives the horizon back on every failure.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "plan/collision_checker.h"
#include "plan/grasp.h"
#include "plan/mppi.h"
#include "plan/policy.h"
#include "sim/panda_ik.h"
#include "sim/panda_kinematics.h"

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
  bool record_frames = false;        // keep the joint trajectory of every execute (pictures)
  // MPPI task cost per rollout state (see panda_executor.cpp): goal_weight * ||q - q*||^2,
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

  // Keys as the fields plus robot.{base_x, base_y, base_yaw_deg, base_offset}, ik.*, grasp.*,
  // mppi.*.
  // Throws nerp::Error naming the file and key.
  static PandaExecutorParams from_config(const Config& section);
};

// One recorded instant of an execution (for frame sequences).
struct PandaFrame {
  sim::PandaJoints q = sim::PandaJoints::Zero();                // (7) radians
  double opening = 0.08;                                        // metres
  int held_world_id = 0;                                        // 0 = nothing held
  Eigen::Isometry3d held_pose = Eigen::Isometry3d::Identity();  // table frame
};

struct PandaStats {                // summed over the executor's life
  std::int64_t control_steps = 0;  // MPPI control steps (each one Mppi::step)
  std::int64_t line_steps = 0;     // steps along interpolated segments (vertical, finishing)
  std::int64_t net_pairs = 0;      // u_ξ pairs scored
  double mppi_seconds = 0;         // inside Mppi::step, costs included
};

class PandaExecutor : public Executor {
 public:
  // collision: u_ξ for the held object vs the others' clouds; null = arm/scene checks only.
  // requires: collision (when given) outlives the executor.
  PandaExecutor(const PandaExecutorParams& params, const PairCollisionModel* collision);
  ~PandaExecutor() override;
  std::string name() const override { return "panda"; }
  // requires: request.perceived and request.node (the grasp needs the observed cloud).
  ExecutionResult execute(sim::World& world, const ExecutionRequest& request) override;

  const sim::PandaJoints& joints() const;         // current arm state (home at construction)
  const sim::PandaConfig& robot() const;          // the base pose of the last execute
  const std::vector<PandaFrame>& frames() const;  // the last execute's, when record_frames
  const PandaStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::plan
