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

  // Keys: goal_tolerance, storage_candidates, storage_rounds, collision_threshold,
  // collision_margin, table_margin. Throws nerp::Error "<file>: <key>: ...".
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

// The heuristic rule for node i of an imagined scene: node j currently sits at its observed
// cloud + offsets(j) (centroid nodes(j, 0:3) + offsets(j)); targets are nodes(j, 3:6).
//   requires: checker.set_scene() with the observed node clouds; nodes (n, 6), offsets (n, 3),
//             0 <= i < n.
//   ensures:  i's goal move when its target is free; else a storage move of one occupant;
//             nullopt when no storage placement survived. Deterministic given rng's state.
std::optional<HeuristicStep> heuristic_step(const Mat& nodes, const Mat& offsets, int i,
                                            const CollisionChecker& checker,
                                            const sim::TableSpec& table,
                                            const HeuristicParams& params, Rng& rng,
                                            CollisionStats* stats = nullptr);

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
