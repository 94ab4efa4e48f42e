#pragma once
// NeRP's planner, Algorithm 1 (paper IV-C), as a Policy: one decision per observation.
//
// Given the perceived scene graph and node clouds: n_rollouts imagined sequences of up to
// ctx.horizon_left steps, each on its own copy of the nodes and clouds. A step encodes the graph
// (f_Θ), samples a node from the normalised selector scores (h_Φ), draws B proposals from B
// replicas of z_i through the δ-proposal net with dropout on (π_Ω), scores them with the goal
// net (r_Ψ), and applies to V_i and the cloud the best-scored one whose moved cloud neither
// leaves the table nor collides with another node's cloud or with a segment that has no node
// (seen now, not matched in the target view) (u_ξ, checked in score order so that best_first
// can stop at the first free one); then it records e = Σ_i ||p_t,i - p_T,i||. That is the
// paper's lines 22-26 with scoring before the collision check; the choice is the same.
// A rollout ends early once every node is within stop_tolerance. The executed decision is the
// first step of the rollout with the least final e (ties: the shorter one), with the placement
// points and cost map of lines 34-38. The rollouts run in lockstep so that every network call
// covers all of them at once. When no rollout has a first step, planner.storage_fallback (not in
// the paper) moves a node to a free storage spot instead of giving up (Decision::fallback);
// planner.rollout_storage (not in the paper) does the same inside every rollout step that had
// no free proposal, and the rollout goes on (an executed one is a Decision::fallback too).
// docs/design.md §8.2 maps each line of Algorithm 1 to the code here; §8.3 lists the switches.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plan/collision_checker.h"
#include "plan/model_bundle.h"
#include "plan/planner_config.h"
#include "plan/policy.h"

namespace nerp::plan {

namespace detail {  // plan/nerp_rollouts.h
struct Attempt;
class FailedMoves;
class RobotMoves;
}  // namespace detail

class NerpPlanner : public Policy {
 public:
  // requires: model (and collision, when config.collision is net) outlive the planner;
  //           collision non-null unless config.collision is none. Throws nerp::Error.
  NerpPlanner(const PlannerConfig& config, const PlannerModel& model,
              const PairCollisionModel* collision);

  // "nerp", with the ablations: "nerp[selector=random,goal=random,proposals=deterministic]".
  std::string name() const override;
  // requires: ctx.perceived and ctx.table set; ctx.horizon_left >= 1 (0 is treated as 1).
  // ensures: stop when every node's observed error is below stop_tolerance (or there is no
  //          node); otherwise a move of a node, or node -1 with `reason` when every proposal
  //          of every try was rejected (and storage_fallback is off or found no free spot).
  //          Deterministic given rng's state.
  // throws: nerp::Error when the graph has more nodes than the model supports.
  Decision decide(const DecisionContext& ctx, Rng& rng) override;

  const PlannerConfig& config() const { return config_; }
  // Collision-check counts over every decision so far.
  const CollisionStats& collision_stats() const { return stats_; }

 private:
  // How a decision ended, as the steps below found it (Decision::reason spells it).
  enum class Outcome {
    kNoNode,           // stop: no node perceived
    kAtGoal,           // stop: every node's observed error below stop_tolerance
    kBeyondRobot,      // stop (robot_aware): kAtGoal for every node the robot can grasp
    kMove,             // the first step of the best rollout (Algorithm 1)
    kRolloutStorage,   // the best rollout's first step is a storage move (rollout_storage)
    kNoMove,           // no rollout has a first step: node -1
    kStorageFallback,  // no rollout has a first step; a storage move instead (storage_fallback)
  };
  static const char* outcome_name(Outcome o);
  std::string reason(Outcome o) const;  // outcome_name, with the counts where there is no move

  // Lines 8-39 into d (all but stop, reason and the total time). The steps, in order:
  // stop_check, the backup copy (CollisionChecker::set_scene), the rollouts (lines 9-32,
  // detail::RolloutSearch in plan/nerp_rollouts.h), check_in_full, then a move (lines 34-38)
  // or no_rollout_move.
  Outcome plan(const DecisionContext& ctx, Rng& rng, Decision& d);
  // Before line 8: kNoNode or kAtGoal when there is nothing to do, else nullopt.
  //   throws: nerp::Error when per has more nodes than the model supports or a cloud per node
  //           is missing.
  std::optional<Outcome> stop_check(const Perceived& per) const;
  // Line 36's X_all needs every on-table proposal of the executed step checked; best_first
  // stopped at the first free one, so the rest are checked here (one query, draws from coll).
  //   requires: checker_.set_scene() for this decision; first from rollout step 0.
  //   ensures:  first.collides(b) is 0 or 1 wherever first.off_table(b) is 0.
  void check_in_full(detail::Attempt& first, Rng& coll, DecisionTiming& tm);
  // No rollout has a first step: node -1 (kNoMove), or with storage_fallback (not in the
  // paper) the storage_fallback move (kStorageFallback: d.node, d.delta, d.fallback, and the
  // one placement point p_t + δ at cost 0).
  Outcome no_rollout_move(const Perceived& per, const sim::TableSpec& table, Rng& r,
                          const detail::FailedMoves& failed, const detail::RobotMoves& robot,
                          Decision& d);
  // storage_fallback: (node, δ) for the first node not at its goal, in the selector's order
  // (its scores of the observed graph; selector: random, a shuffle from rng), with a
  // detail::storage_move in the observed scene (storage_rounds rounds) that `failed` does not
  // refuse and the robot can make (robot_aware: graspable nodes, reachable spots); nullopt when
  // there is none. requires: checker_.set_scene() for this decision.
  std::optional<std::pair<int, Vec3>> storage_fallback(const Perceived& per,
                                                       const sim::TableSpec& table, Rng& rng,
                                                       const detail::FailedMoves& failed,
                                                       const detail::RobotMoves& robot);

  PlannerConfig config_;
  const PlannerModel& model_;
  CollisionChecker checker_;
  CollisionStats stats_;
};

}  // namespace nerp::plan
