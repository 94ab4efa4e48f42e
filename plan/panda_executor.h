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
// the table), kDrop (physical grasp: it slipped from the fingers). A collision or timeout while
// the object is held drops it from its last contact-free pose; the mode stays kCollision or
// kTimeout (kDrop when it slipped). With guarded_place, the held object's contact on the place
// descent is not a collision: it is released there and judged as a placement. Failure
// messages name the stage ("approaching: ", "lifting: ", "carrying: ", "lowering: ", ...). The
// runner gives the horizon back on every failure.
//
// The parts, one concept a file: the settings (plan/panda_params.h), the tuning constants
// (plan/panda_tuning.h), the clouds (plan/panda_clouds.h), the MPPI segment cost
// (plan/panda_segment_cost.h), the motion primitives (plan/panda_motion.h), the grasp and
// placement plans (plan/panda_plans.h), and the placement judgement shared with the teleport
// executor (plan/placement_check.h).
#include <memory>
#include <string>
#include <vector>

#include "plan/collision_checker.h"
#include "plan/panda_motion.h"
#include "plan/panda_params.h"
#include "plan/policy.h"

namespace nerp::plan {

class PandaExecutor : public Executor {
 public:
  // collision: u_ξ for the held object vs the others' clouds; null = arm/scene checks only.
  // requires: collision (when given) outlives the executor.
  PandaExecutor(const PandaExecutorParams& params, const PairCollisionModel* collision);
  ~PandaExecutor() override;
  std::string name() const override { return "panda"; }
  // requires: request.perceived and request.node (the grasp needs the observed cloud).
  ExecutionResult execute(sim::World& world, const ExecutionRequest& request) override;
  // The arm's reach and grasps for robot-aware planning (plan/panda_feasibility.h).
  MoveFeasibility* feasibility() override;

  const sim::PandaJoints& joints() const;         // current arm state (home at construction)
  const sim::PandaConfig& robot() const;          // the base pose of the last execute
  const std::vector<PandaFrame>& frames() const;  // the last execute's, when record_frames
  const PandaStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::plan
