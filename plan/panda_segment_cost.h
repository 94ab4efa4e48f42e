#pragma once
// The MPPI task cost of one motion segment of the Panda executor: reach the joint target q*
// while keeping the arm off the scene and, when holding, the held object's cloud off the table
// and off the other objects' clouds. For every rollout k and state t = 1..T of an MppiBatch:
//   goal_weight * ||q_t - q*||^2
//   + clearance_weight * (arm_clearance - d)^2   while the arm is within arm_clearance (d < c)
//   + contact_cost                               when the arm is in contact (d < -kContact)
//   + contact_cost                               when the held cloud's box dips below z = 0
//   + net_cost per other object                  with u_ξ(held at q_t, other) > threshold
// d is Bullet's signed distance of the arm to the true world (the robot's own model of its
// workspace), the held object and the base left out. u_ξ runs at t = 1, every net_time_stride-th
// t and t = T, on the pairs whose bounding spheres come within collision_margin; beyond
// max_net_pairs only the deepest sphere overlaps are scored (the rest count as free), so one
// iteration's net time is bounded. Internal to plan/panda_*.cpp.
#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "plan/collision_checker.h"
#include "plan/mppi.h"
#include "plan/panda_clouds.h"
#include "plan/panda_params.h"
#include "sim/panda_body.h"
#include "sim/world.h"

namespace nerp::plan::panda {

class SegmentCost : public MppiCost {
 public:
  // held, others, model: null when not holding (arm terms only). net_pairs counts the u_ξ pairs
  // scored. requires: every reference outlives the cost.
  SegmentCost(const PandaExecutorParams& params, const sim::PandaKinematics& kin,
              const sim::World& world, const sim::PandaJoints& target, double opening,
              int exclude_id, const HeldCloud* held, const std::vector<OtherCloud>* others,
              const PairCollisionModel* model, Rng& rng, std::int64_t& net_pairs);

  // b.states ((K * (T + 1)), 7) -> (K) task cost per rollout.
  Eigen::VectorXd evaluate(const MppiBatch& b) override;

 private:
  // A held-object/other-object pair whose bounding spheres are within collision_margin.
  struct PairRef {
    int k;  // rollout
    Eigen::Isometry3d tcp;
    int other;   // index into *others_
    double gap;  // between the bounding spheres, negative when they overlap
  };

  // Adds state t of rollout k's goal, clearance and contact terms to cost, and its sphere pairs
  // (on the net's time steps) to refs.
  void add_state(int k, int t, int horizon, const sim::PandaJoints& q, double& cost,
                 std::vector<PairRef>& refs) const;
  // Adds net_cost to cost(k) for every pair of refs that u_ξ finds colliding.
  void add_net_costs(std::vector<PairRef>& refs, Eigen::VectorXd& cost);

  const PandaExecutorParams& p_;
  const sim::PandaKinematics& kin_;
  const sim::World& world_;
  sim::PandaJoints target_;
  double opening_;
  const HeldCloud* held_;
  const std::vector<OtherCloud>* others_;
  const PairCollisionModel* model_;
  Rng& rng_;
  std::int64_t& net_pairs_;
  sim::PandaQuery query_;
};

}  // namespace nerp::plan::panda
