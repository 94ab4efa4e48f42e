#pragma once
// The Panda's side of robot-aware planning (issue 19; docs/design.md §17): which of the
// planner's moves the arm can make, judged from the view the planner plans in, without moving
// the arm. A node is graspable when the executor's own grasp search (plan/grasp.h, with the
// executor's parameters and finger reach) finds a grasp of its observed cloud among the other
// clouds. A move of a node from displacement `from` to displacement `to` is feasible when, for
// one of the node's best grasps (the best candidate and the same turned by pi, as the executor
// tries them first), the pre-grasp and grasp poses moved by `from` and the pre-place and place
// poses moved by `to` all have IK solutions by the executor's own test (panda::solve_waypoint:
// within reach, clear of the joint limits; from the home posture here, from the arm's state in
// the executor, so the two may differ where only some starts reach a pose). A pose's answer is
// cached on a grid
// (5 mm, 2.5 degrees of yaw) and computed at the cell's centre with a stream seeded by the
// cell, so it does not depend on the order of the questions; one feasibility object serves one
// episode (the executor is made anew per episode).
//
// At the place, the hand must also come down clear of the other objects: the fingers (closed on
// the object) and the palm, swept from the pre-place pose down (plan/grasp.h's boxes), must
// keep the grasp's obstacle_margin from the other nodes' observed clouds (where they stand
// now). Most of the executor's "no ik" failures were descents that touched a neighbour of the
// place ("without a straight segment"), not reach.
//
// Not judged here (the executor finds them, and a failed execution is remembered by the
// planner's failed-move memory): the arm's path and clearance above the hand (MPPI and the
// capsules of the links), the placement's clearance (u_ξ), other objects where an imagined
// earlier move put them, a grasp that an imagined earlier move blocked.
#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "plan/grasp.h"
#include "plan/panda_params.h"
#include "plan/policy.h"
#include "sim/panda_ik.h"

namespace nerp::plan {

class PandaFeasibility : public MoveFeasibility {
 public:
  // finger_reach: metres the fingers may go into an object (the executor's hand body).
  PandaFeasibility(const PandaExecutorParams& params, double finger_reach);

  void locate_robot(const sim::TableSpec& world_table,
                    const Eigen::Isometry3d& planner_from_world) override;
  void prepare(const Perceived& perceived, const sim::TableSpec& table) override;
  bool graspable(int node) const override;
  // requires: prepare()'s perceived view outlives the calls until the next prepare().
  bool feasible(int node, const Vec3& to, const Mat& offsets) override;

  std::int64_t ik_solves() const { return ik_solves_; }  // cache misses so far

 private:
  bool reachable(const Eigen::Isometry3d& tcp);                      // the cached IK test
  bool can_hold(const Eigen::Isometry3d& grasp, const Vec3& shift);  // the pose and its approach
  // The hand holding node's object with grasp g, moved by `to`, lowered from the pre-place among
  // the other clouds displaced by offsets (n, 3).
  bool hand_clear(int node, const GraspCandidate& g, const Vec3& to, const Mat& offsets) const;

  const PandaExecutorParams& p_;
  double finger_reach_;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();  // the robot's, in the planner's frame
  std::optional<sim::PandaConfig> located_;                 // locate_robot's robot, planner frame
  std::unique_ptr<sim::PandaKinematics> kin_;
  std::unique_ptr<sim::PandaIk> ik_, seed_only_;
  GraspParams grasp_params_;                             // the executor's, finger reach applied
  std::vector<std::vector<GraspCandidate>> candidates_;  // per node: the grasps tried, best first
  std::vector<std::vector<Eigen::Isometry3d>> grasps_;   // per node: their TCP poses and half turns
  const Perceived* per_ = nullptr;                       // prepare()'s view
  std::vector<Mat> unmatched_;                           // its segments without a node (P_j, 3)
  std::unordered_map<std::uint64_t, bool> reach_;        // grid cell -> IK found
  std::int64_t ik_solves_ = 0;
};

}  // namespace nerp::plan
