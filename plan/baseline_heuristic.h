#pragma once
// The paper's classical heuristic baseline (V-A, "heuristic, parallelized"): the model-based
// expert's greedy rule on what perception gives (segmentation, alignment, node clouds) instead
// of ground truth, with a collision model on clouds instead of Bullet.
//
// Once the current and target objects are paired (the perceived scene graph), it keeps a
// randomly selected object i until i is at its target. If i's target (its cloud shifted by
// δ = p_T - p_t) collides with another node's observed cloud, that occupant is moved to storage:
// storage_candidates placements sampled uniformly on the table in one batched collision query
// (plan/storage_search.h), rejecting every one that leaves the table, collides with another
// object where it stands or with i at its target; a random survivor is executed. Otherwise i
// moves by δ = p_T - p_t.
//
// heuristic_step() is that rule for one object of a (possibly imagined) scene; the random
// baseline (plan/baseline_random.h) calls it inside its rollouts.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/config.h"
#include "plan/collision_checker.h"
#include "plan/policy.h"

namespace nerp::plan {

struct HeuristicParams {
  // A node whose observed centroids are this close (||p_t - p_T||, metres) is at its target.
  double goal_tolerance = 0.003;
  int storage_candidates = 32;  // placements per batched storage query
  int storage_rounds = 4;       // queries before a storage search gives up
  // CollisionChecker settings (plan/collision_checker.h, as the NeRP planner's).
  double collision_threshold = 0.5;
  double collision_margin = 0.02;
  double table_margin = 0.005;
  // What NeRP's planner gets that is not learned, for the "matched" baselines (issue 15); both
  // off by default (the paper's baselines, today's behaviour):
  // failed_move_radius > 0: a move that failed in execution since the scene last changed is
  // not tried again (repeats_failed_move, as planner.failed_move_radius): a goal move that
  // repeats one leaves the object out for this decision, a storage spot that repeats one is
  // not drawn. In the random baseline it applies to a rollout's first step (the real one).
  double failed_move_radius = 0;
  // true: when no object can be moved, answer "no action" (node -1) instead of stopping, as
  // NeRP's planner does when every proposal was rejected: the episode runner counts a failed
  // step that costs no budget and asks again (new random storage draws), up to
  // episode.max_failed_executions in a row.
  bool no_action_retry = false;

  // Keys: goal_tolerance, storage_candidates, storage_rounds, collision_threshold,
  // collision_margin, table_margin, failed_move_radius, no_action_retry (the last two read only
  // when given, so that configs without them keep their fingerprint). Throws nerp::Error
  // "<file>: <key>: ...".
  static HeuristicParams from_config(const Config& section);
};

// A stand-in for u_ξ with no training: two clouds collide when some pair of their points is
// closer than `gap` in the table plane (objects stand on the table, so overlapping footprints
// collide at any height). Probabilities are 0 or 1. Clouds are thinned to `points` first.
class CloudGapPairModel : public PairCollisionModel {
 public:
  // requires: gap >= 0, points >= 1.
  explicit CloudGapPairModel(double gap = 0.005, int points = 256);
  std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng& rng) const override;
  int input_points() const override { return points_; }

 private:
  double gap_;
  int points_;
};

struct HeuristicStep {
  int node = -1;              // node to move
  Vec3 delta = Vec3::Zero();  // its translation (table frame, z = 0)
  bool to_goal = false;       // false: a storage move of i's occupant
};

// A move (node, δ) the caller refuses (e.g. one that failed in execution); empty: none.
using MoveFilter = std::function<bool(int node, const Vec3& delta)>;

// The heuristic rule for node i of an imagined scene: node j currently sits at its observed
// cloud + offsets(j) (centroid nodes(j, 0:3) + offsets(j)); targets are nodes(j, 3:6).
//   requires: checker.set_scene() with the observed node clouds; nodes (n, 6), offsets (n, 3),
//             0 <= i < n.
//   ensures:  i's goal move when its target is free (and `refuse` does not refuse it); else a
//             storage move of one occupant (a spot `refuse` does not refuse); nullopt when i's
//             goal move is refused or no storage placement survived. Deterministic given rng's
//             state.
std::optional<HeuristicStep> heuristic_step(const Mat& nodes, const Mat& offsets, int i,
                                            const CollisionChecker& checker,
                                            const sim::TableSpec& table,
                                            const HeuristicParams& params, Rng& rng,
                                            CollisionStats* stats = nullptr,
                                            const MoveFilter& refuse = {});

// The matched baselines' failed-move memory for the real step (offsets zero): refuses a move
// of node j from its observed centroid nodes(j, 0:3) that repeats one of ctx.failed_moves.
// Empty when params.failed_move_radius is 0 or nothing failed. requires: ctx and nodes (n, 6)
// outlive the filter.
MoveFilter failed_move_filter(const HeuristicParams& params, const DecisionContext& ctx,
                              const Mat& nodes);

// Σ_j ||p_t,j + offsets(j) - p_T,j||: Algorithm 1's e for an imagined scene. nodes (n, 6),
// offsets (n, 3).
double imagined_error(const Mat& nodes, const Mat& offsets);

class HeuristicPolicy : public Policy {
 public:
  // collision null: no collision test (every target counts as free; storage only avoids the
  // table edge). requires: collision outlives the policy.
  HeuristicPolicy(const HeuristicParams& params, const PairCollisionModel* collision);

  std::string name() const override { return "heuristic"; }
  // requires: ctx.perceived, ctx.table. ensures: stop when every node is within goal_tolerance,
  // or when no object can be moved (reason says which); else a move of a perceived node.
  // The selected object is remembered by its target centroid across decisions; a new episode
  // starts when ctx.step == 0.
  Decision decide(const DecisionContext& ctx, Rng& rng) override;

 private:
  HeuristicParams params_;
  CollisionChecker checker_;
  std::optional<Vec3> picked_target_;  // p_T of the object being brought to its target
};

}  // namespace nerp::plan
