#pragma once
// The paper's classical random baseline (V-A, "random, parallelized"): Algorithm 1's
// multi-rollout structure with the learned parts replaced. Each of n_rollouts imagined
// sequences (up to ctx.horizon_left steps, on its own copy of the node offsets) picks a random
// object not at its target and takes the classical heuristic's move for it (its target when
// free, else a random collision-free storage placement for an occupant; plan/baseline_heuristic.h)
// and records e = Σ_i ||p_t,i - p_T,i||. The first step of the rollout with the least final e
// (ties: the shorter one) is executed; then the scene is observed again and replanned.
#include <string>

#include "core/config.h"
#include "plan/baseline_heuristic.h"
#include "plan/policy.h"

namespace nerp::plan {

struct RandomRolloutParams {
  int n_rollouts = 4;
  HeuristicParams heuristic;  // the per-step rule and its collision settings

  // Keys: n_rollouts and the HeuristicParams keys. Throws nerp::Error "<file>: <key>: ...".
  static RandomRolloutParams from_config(const Config& section);
};

class RandomRolloutPolicy : public Policy {
 public:
  // collision null: no collision test. requires: collision outlives the policy.
  RandomRolloutPolicy(const RandomRolloutParams& params, const PairCollisionModel* collision);

  std::string name() const override { return "random"; }
  // requires: ctx.perceived, ctx.table. ensures: stop when every node is within goal_tolerance
  // or no rollout found a move; else the best rollout's first move (rollout_error, rollouts,
  // rollout_steps filled). Deterministic given rng's state.
  Decision decide(const DecisionContext& ctx, Rng& rng) override;

 private:
  RandomRolloutParams params_;
  CollisionChecker checker_;
};

}  // namespace nerp::plan
