#pragma once
// The paper's model-based expert (V-A) as a Policy: it reads the true world (object ids, poses,
// shapes) and checks collisions with Bullet, exactly like the datagen expert
// (sim/expert_planner.h) whose storage search it shares, but one decision per call so that the
// episode runner executes it with the same executor, step limit (horizon 2|K|) and metrics as
// every other method. Until every object is within goal_tolerance of its goal: keep (or pick at
// random) an object not at its goal; if its goal is occupied, move a random occupant to a random
// feasible storage spot; else move it to its goal.
#include <memory>
#include <string>

#include "core/config.h"
#include "plan/policy.h"
#include "sim/expert_planner.h"

namespace nerp::plan {

struct ExpertPolicyParams {
  // storage_gap, edge_margin, storage_attempts, reselect_each_step as the datagen expert;
  // max_steps is not used (the episode's horizon is the step limit).
  sim::ExpertParams expert;
  // An object whose true base centre is this close to its goal (xy, metres) is at its goal.
  // Executed moves settle the object, so it rarely lands exactly; the expert corrects the rest.
  double goal_tolerance = 0.001;

  // Keys: storage_gap, edge_margin, storage_attempts, reselect_each_step, goal_tolerance.
  // Throws nerp::Error "<file>: <key>: ..." on a bad value.
  static ExpertPolicyParams from_config(const Config& section);
};

class ExpertPolicy : public Policy {
 public:
  explicit ExpertPolicy(const ExpertPolicyParams& params = {});
  ~ExpertPolicy() override;

  std::string name() const override { return "expert"; }
  bool uses_perception() const override { return false; }
  // requires: ctx.world, ctx.scene, ctx.world_ids set (throws nerp::Error otherwise).
  // ensures:  stop when every object is at its goal, or when no goal can be freed (no storage
  //           spot found for any occupant); else a move of ctx.scene object `object` by
  //           `delta` (table frame, z = 0). A new episode starts when ctx.step == 0.
  Decision decide(const DecisionContext& ctx, Rng& rng) override;

 private:
  struct State;
  ExpertPolicyParams params_;
  std::unique_ptr<State> state_;  // the policy's own Bullet world and the picked object
};

}  // namespace nerp::plan
