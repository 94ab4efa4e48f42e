#pragma once
// Algorithm 1 lines 9-32 for NerpPlanner::decide: the imagined rollouts of one decision, and
// the planner's switches that act inside them. Internal to plan/nerp_planner.cpp and
// plan/nerp_rollouts.cpp; docs/design.md §8.2 maps each line of Algorithm 1 to a function here.
//
// R = n_rollouts rollouts start from the observed graph (line 8's backup copy) and advance in
// lockstep: imagined step s runs over the A rollouts still going, so that every network call
// covers all of them. Shapes: n nodes, H the encoder width, B = num_proposals, P the rollouts
// of the current draw (P <= A <= R). One step of one rollout, and where it is computed:
//   z = f_Θ(V)                                 (n, H)  encode           line 15
//   ρ = h_Φ(z)                                 (n, 1)  encode           line 16
//   i ~ Mult(σ(ρ) / Σ σ(ρ))                            draw_nodes       line 17
//   δ_b = π_Ω(z_i, V_i), b < B, dz = 0         (B, 3)  draw_proposals   line 18
//   v_b = r_Ψ(z_i, V_i, δ_b)                   (B)     score            line 25
//   on_table(X̂_b), then u_ξ(X̂_b, X_k) <= ε             screen_table, collision_rounds  lines 19-24
//   j = the first free b in order of v                 collision_rounds line 26
//   V_i += δ_j, X_i += δ_j, e = Σ_k ‖p_t,k − p_T,k‖     apply_move       lines 27-30
// When every proposal of a draw is rejected, the node and its proposals are drawn again, up
// to resample_tries times (try_moves); a rollout still without a move is stuck and ends
// (end_stuck). Line 32 (best) picks the rollout whose first step is executed.
//
// Not in the paper (docs/design.md §8.3), each in a function of its own: goal_snap_radius
// (snap_to_goal), skip_nodes_at_goal (sample_node's skip_at_goal), failed_move_radius
// (FailedMoves, asked by screen_table and the storage searches), rollout_storage (store_node).
//
// Random streams: `r` (the decision's) gives, in this order within a draw, one node draw per
// rollout of the draw (in the draw's order), the dropout masks of all B * P proposal rows in
// one call, then (goal: random) one shuffle per rollout; after the draws of a step, one node
// draw and the storage spots per stuck rollout (rollout_storage). `coll` gives the collision
// net's input subsamples, one batched query per round.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "autograd/ops.h"
#include "core/rng.h"
#include "core/tensor.h"
#include "plan/collision_checker.h"
#include "plan/model_bundle.h"
#include "plan/perception.h"
#include "plan/planner_config.h"
#include "plan/policy.h"
#include "plan/storage_search.h"
#include "sim/table.h"

namespace nerp::plan::detail {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// A stage's start: the clock and autograd's GEMM FLOP counter.
struct Stamp {
  Clock::time_point time;
  std::int64_t flops;
};
inline Stamp stamp() {
  return {Clock::now(), ag::gemm_flops()};
}
// seconds += the time since s; gflop += the GEMM work since s.
inline void add_since(const Stamp& s, double& seconds, double& gflop) {
  seconds += since(s.time);
  gflop += static_cast<double>(ag::gemm_flops() - s.flops) * 1e-9;
}

// nodes (n, 6) -> (n) ‖p_t,i − p_T,i‖
std::vector<double> node_errors(const Mat& nodes);
double max_of(const std::vector<double>& v);  // requires: v not empty
double sum_of(const std::vector<double>& v);
// The nodes whose error is at least tol, in index order.
std::vector<int> nodes_not_at_goal(const std::vector<double>& errors, double tol);

// Line 17: i ~ Mult(ρ / Σρ) with ρ = σ(logits(row0 + i, 0)), i < n = errors.size(); logits
// null (selector: random): uniform among the nodes with errors > tol.
// skip_at_goal (not in the paper: skip_nodes_at_goal, and always for rollout storage): ρ of
// the nodes with errors <= tol is 0, unless every node is within tol.
// takeable (robot_aware): null, or (n) 0 for the nodes no grasp can take: their ρ is 0, and the
// fallback below is over the others.
//   requires: logits (rows >= row0 + n, 1) when set; n >= 1.
//   ensures:  0 <= i < n; uniform over all (takeable) nodes when every weight is 0; one draw
//             from rng.
int sample_node(const Mat* logits, Index row0, const std::vector<double>& errors, double tol,
                bool skip_at_goal, Rng& rng, const std::vector<char>* takeable = nullptr);

// One step's draw for one rollout: the node, B proposals, their goal scores, what the checks
// found, and the order in which candidates are tried (best score first, or random).
struct Attempt {
  int rollout = 0;
  int node = 0;
  Mat deltas;     // (B, 3)
  RowVec scores;  // (B) goal probability, -1 when not computed
  // (B) goal logits: the ranking (argmax v is the same, but sigmoid rounds every logit above
  // ~17 to exactly 1.0f, and a well-trained r_Ψ gives many such proposals)
  RowVec logits;
  std::vector<std::uint8_t> off_table;   // (B) rejected before the collision test (any reason)
  std::vector<std::uint8_t> infeasible;  // (B) of those, by the robot (robot_aware)
  std::vector<std::int8_t> collides;     // (B) -1 not checked, 0 free, 1 collides
  std::vector<int> order;                // on-table candidates in checking order
  std::size_t cursor = 0;                // best_first: next candidate to check
  int pick = -1;                         // the chosen proposal, -1 while none is known free
  bool storage = false;                  // rollout_storage: deltas is the one storage move found
};

struct Step {
  int node = 0;
  Vec3 delta = Vec3::Zero();
  double score = -1;
  double error = 0;  // e after the step
};

struct Rollout {
  Mat nodes;    // (n, 6) imagined V
  Mat offsets;  // (n, 3) displacement of each node's cloud from the observation
  std::vector<Step> steps;
  Attempt first;  // the draw behind steps[0] (or the last failed draw at step 0)
  bool done = false;
  double error = 0;  // e now
};

// failed_move_radius (not in the paper): the real step does not repeat a move that failed in
// execution since the scene last changed; after a failed execution the world is as it was, so
// the same move would fail again.
class FailedMoves {
 public:
  // observed (n, 6): the perceived graph's nodes. moves: null or the failed moves, oldest
  // first. radius <= 0: off. requires: observed and moves outlive this.
  FailedMoves(const Mat& observed, const std::vector<FailedMove>* moves, double radius)
      : observed_(observed), moves_(moves), radius_(radius) {}
  // Whether node `node` moved by `delta` from its observed position repeats a failed move: the
  // same object (its node within 2 cm of where it was) landing within radius of the failed
  // destination (x, y only). false when off.
  bool refuses(int node, const Vec3& delta) const;

 private:
  const Mat& observed_;
  const std::vector<FailedMove>* moves_;
  double radius_;
};

// robot_aware (not in the paper, issue 19): the executor's judgement of the robot's moves;
// without one (teleport, or robot_aware off) every move is possible. `moves` false
// (robot_aware: grasp): only graspability is asked, every move of a graspable node is possible.
class RobotMoves {
 public:
  RobotMoves(MoveFeasibility* f, bool moves) : f_(f), moves_(moves) {}
  bool on() const { return f_ != nullptr; }
  bool graspable(int node) const { return !f_ || f_->graspable(node); }
  // Node `node` moved to displacement `to` in the scene displaced by offsets (n, 3).
  bool can(int node, const Vec3& to, const Mat& offsets) const {
    return !f_ || !moves_ || f_->feasible(node, to, offsets);
  }

 private:
  MoveFeasibility* f_;
  bool moves_;
};

// A storage translation for node i of the scene whose node clouds are displaced by `offsets`
// (n, 3) from the observation `observed` (n, 6), `nodes` (n, 6) being that scene's graph: a
// spot free where everything stands and clear of every other node of `pending` (i itself is
// skipped) standing at its target (dz = 0: the executor settles objects), not refused by
// `reject`; nullopt when `search` finds none. The checker's draws follow the query order:
// where everything stands first, then `pending`'s order.
//   requires: checker.set_scene() with the n observed node clouds; 0 <= i < n.
std::optional<Vec3> storage_move(const CollisionChecker& checker, CollisionStats& stats,
                                 const Mat& observed, const Mat& nodes, const Mat& offsets, int i,
                                 const std::vector<int>& pending, const sim::TableSpec& table,
                                 const StorageSearch& search, Rng& rng,
                                 const std::function<bool(const Vec3&)>& reject);

// The R rollouts of one decision (lines 9-32).
class RolloutSearch {
 public:
  // requires: checker.set_scene() with per's n >= 1 node clouds; every argument outlives the
  //           search; horizon >= 1; r and coll the decision's streams (see the top).
  RolloutSearch(const PlannerConfig& config, const PlannerModel& model,
                const CollisionChecker& checker, CollisionStats& stats, const Perceived& per,
                const sim::TableSpec& table, const FailedMoves& failed, const RobotMoves& robot,
                int horizon, Rng& r, Rng& coll, DecisionTiming& timing);

  // Lines 9-31: every rollout until it ends (every node within stop_tolerance, the horizon,
  // or stuck).
  void run();
  // Line 32: the rollout with the least final e, -1 when no rollout has a step. Rollouts that
  // reached the stop tolerance count as equally good (their errors differ by float noise
  // only) and the shortest wins; among the others, ties go to fewer steps; then the lowest id.
  int best() const;
  // requires: 0 <= k < n_rollouts.
  const Rollout& rollout(int k) const { return ro_[static_cast<std::size_t>(k)]; }

 private:
  // Lines 15-16 for the rollouts `active` (A of them): z (A * n, H), row a * n + i is node i of
  // active[a]; logits (A * n, 1), empty for selector: random. Step 0 encodes the observed
  // graph once and replicates it.
  struct Encoded {
    Mat z;
    Mat logits;
    const Mat* selector() const { return logits.size() ? &logits : nullptr; }
  };
  // The proposal nets' inputs of one draw: B replicas per attempt of z_i (P * B, H) and of the
  // node features V_i (P * B, 6), the frame the nets may predict δ in.
  struct Rows {
    Mat z;
    Mat v;
  };

  // One imagined step s over every rollout still going; false when none is.
  bool step(int s);
  std::vector<int> active_rollouts() const;
  Encoded encode(const std::vector<int>& active, int s);
  // Lines 17-30 for the rollouts pending (indices into active); returns those still without a
  // move (the stuck ones when it was the last try).
  std::vector<Index> try_moves(const Encoded& enc, const std::vector<int>& active,
                               const std::vector<Index>& pending, int s);
  // Line 17: one attempt per pending rollout, rollout and node set (one draw from r each).
  std::vector<Attempt> draw_nodes(const Encoded& enc, const std::vector<int>& active,
                                  const std::vector<Index>& pending);
  Rows proposal_rows(const Encoded& enc, const std::vector<Attempt>& at,
                     const std::vector<Index>& pending) const;
  // Line 18: (P * B, 3) proposals, dropout masks from r when proposals: stochastic; dz = 0
  // (objects stay on the table, the executor settles them; expert moves have dz = 0).
  Mat draw_proposals(const Rows& rows);
  // goal_snap_radius (not in the paper): a proposal within the radius of attempt k's imagined
  // p_T − p_t (dz = 0) becomes it, before every check, so the checked δ is the executed one.
  // deltas (P * B, 3), row k * B + b is proposal b of at[k].
  void snap_to_goal(const std::vector<Attempt>& at, Mat& deltas) const;
  // Line 25: (P * B, 1) goal logits, empty for goal: random.
  Mat goal_logits(const Rows& rows, const Mat& deltas);
  // x.deltas, x.logits, x.scores from row block k of deltas and logits (empty: goal: random,
  // logits 0 and scores -1).
  void score(Attempt& x, Index k, const Mat& deltas, const Mat& logits) const;
  // Line 22, the table part: off_table(b) = the moved footprint leaves the table, (step 0)
  // FailedMoves refuses it, or (robot_aware) the robot cannot make the move (infeasible(b));
  // order = the others.
  void screen_table(Attempt& x, int s) const;
  // The checking order: by goal logit (stable), or a random one (goal: random, one shuffle
  // from r) so that the first collision-free proposal is a random one.
  void rank(Attempt& x);
  // Lines 22-24 and 26: collision queries in order, all at once (collision_check: all) or
  // collision_chunk per attempt per round (best_first) until each attempt has a free pick or
  // no candidate left. One batched query per round (draws from coll).
  void collision_rounds(std::vector<Attempt>& at);
  // The next round's queries; who(q) = (attempt, proposal) of query q.
  std::vector<CollisionChecker::Query> next_queries(
      std::vector<Attempt>& at, std::vector<std::pair<std::size_t, int>>& who) const;
  // Sets each attempt's pick to its first free candidate in checking order; whether another
  // round is needed.
  static bool take_first_free(std::vector<Attempt>& at);
  // Lines 26-30 for every attempt with a pick; step 0's attempts are kept as Rollout::first.
  // Returns the pending entries of the attempts without one.
  std::vector<Index> apply_picks(const std::vector<Attempt>& at, const std::vector<Index>& pending,
                                 int s);
  // Lines 27-30: V_i += δ, X_i += δ (the cloud's offset), e, the step recorded; the rollout
  // ends when every node is within stop_tolerance or at the horizon.
  void apply_move(Rollout& rr, int node, const Vec3& delta, double score, int s) const;
  // Every stuck rollout ends, or (rollout_storage) goes on by storing a node (store_node).
  void end_stuck(const Encoded& enc, const std::vector<int>& active,
                 const std::vector<Index>& stuck, int s);
  // rollout_storage (not in the paper): a node of the selector's draw (always skipping nodes at
  // their goal) moved by one round of the storage search in the rollout's imagined scene, clear
  // of the other pending nodes' targets; at step 0 it becomes the rollout's first attempt (one
  // checked, free proposal). Kept to one round because it runs for every stuck rollout.
  void store_node(const Encoded& enc, Index a, Rollout& rr, int s);

  const PlannerConfig& config_;
  const PlannerModel& model_;
  const CollisionChecker& checker_;
  CollisionStats& stats_;
  const Perceived& per_;
  const sim::TableSpec& table_;
  const FailedMoves& failed_;
  const RobotMoves& robot_;
  const int horizon_, n_, B_;
  Rng& r_;
  Rng& coll_;
  DecisionTiming& tm_;
  std::vector<Rollout> ro_;
  std::vector<char> takeable_;  // (n) robot_.graspable(i), when robot_.on()
  const std::vector<char>* takeable() const { return robot_.on() ? &takeable_ : nullptr; }
};

}  // namespace nerp::plan::detail
