#pragma once
// The interfaces between planners, executors and the episode runner.
//
// A Policy makes one decision per call (Algorithm 1 is re-run after every executed action:
// observe, re-segment, re-align, replan). Perception-based policies (NeRP, its ablations, the
// classical baselines) read `perceived`; the model-based expert reads the ground truth
// (`world`, `scene`), as the paper's expert does. An Executor carries a decision out on the
// true world (plan/teleport_executor.h, or the simulated Panda of plan/panda_executor.h).
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"
#include "plan/outcome.h"
#include "plan/perception.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace nerp::plan {

// A perceived node's executed translation that failed: from its observed position to there.
struct FailedMove {
  Vec3 from = Vec3::Zero();  // p_t of the node when it was tried, table frame, metres
  Vec3 to = Vec3::Zero();    // from + delta
};

// Whether moving the node observed at `from` by `delta` repeats one of `failed` (null: none):
// the same object (its node within 2 cm of where it was) sent within `radius` (table plane) of
// the failed destination. After a failed execution the world is as it was, so that move would
// fail again. radius <= 0: never. Shared by the NeRP planner and the matched baselines
// (planner.failed_move_radius, settings.failed_move_radius).
inline bool repeats_failed_move(const std::vector<FailedMove>* failed, const Vec3& from,
                                const Vec3& delta, double radius) {
  if (radius <= 0 || !failed) return false;
  for (const FailedMove& f : *failed)
    if ((from - f.from).head<2>().norm() < 0.02f && (from + delta - f.to).head<2>().norm() < radius)
      return true;
  return false;
}

// When a successful execution makes the failed moves worth trying again (episode.failed_moves).
//  kOnSuccess: all of them (the scene changed somewhere).
//  kWhenUnblocked: only those the move may have unblocked: a failed destination within
//    kUnblockRadius of where the moved object stood (it may have been what was in the way), or
//    the moved object's own (its node is elsewhere now, so they no longer match anyway). A
//    success elsewhere leaves a blocked placement blocked: without this the planner retried a
//    blocked swap after every unrelated success (validation problem 157, README).
enum class FailedMoveForget { kOnSuccess, kWhenUnblocked };
inline constexpr double kUnblockRadius = 0.15;  // metres: two of the largest footprints' radii

// moved_from: the successfully moved node's p_t (table frame, metres).
inline void forget_failed_moves(std::vector<FailedMove>& failed, const Vec3& moved_from,
                                FailedMoveForget how) {
  if (how == FailedMoveForget::kOnSuccess) {
    failed.clear();
    return;
  }
  std::erase_if(failed, [&](const FailedMove& f) {
    return (f.to - moved_from).head<2>().norm() < kUnblockRadius ||
           (f.from - moved_from).head<2>().norm() < 0.02;
  });
}

// What the robot that carries the moves out can do (issue 19; docs/design.md §17), as its
// executor judges it from the view the planner plans in. The planner rejects a move the robot
// cannot make as it rejects a colliding one (planner.robot_aware). The teleport executor can
// make every move and supplies none.
class MoveFeasibility {
 public:
  virtual ~MoveFeasibility() = default;
  // Once per episode, before prepare(), when the planner's frame is not the world's (a table
  // estimated from the view, docs/design.md §15): the robot is the one that stands at the
  // simulator's table `world_table`, and planner_from_world maps the world's frame into the
  // planner's. Without it the robot is placed at prepare()'s table, in its frame.
  virtual void locate_robot(const sim::TableSpec& world_table,
                            const Eigen::Isometry3d& planner_from_world) = 0;
  // Once per decision, before any other call but locate_robot: the view the moves are planned
  // in and the table.
  virtual void prepare(const Perceived& perceived, const sim::TableSpec& table) = 0;
  // Whether some grasp of node `node`'s observed cloud exists (the executor's own grasp search).
  virtual bool graspable(int node) const = 0;
  // Whether node `node` can be picked and put down displaced by `to` from where it was observed,
  // in the scene where every node's cloud is displaced by `offsets` (n, 3) from where it was
  // observed (a rollout's imagined scene; all zero for the observed one): node `node` is picked
  // at its row, the hand comes down among the others at theirs. Table frame, metres; z ignored.
  virtual bool feasible(int node, const Vec3& to, const Mat& offsets) = 0;
};

// What a policy may look at for one decision.
struct DecisionContext {
  const Perceived* perceived = nullptr;   // this view's graph and clouds (perception policies)
  const sim::World* world = nullptr;      // true world (the expert only)
  const sim::SceneSpec* scene = nullptr;  // shapes and target poses (the expert only)
  const std::vector<int>* world_ids = nullptr;  // (K) scene object k -> World id
  const sim::TableSpec* table = nullptr;        // the table top (every policy may know its extents)
  int horizon_left = 0;                         // h: decisions left in the budget
  int step = 0;                                 // actions executed so far in the episode
  // Moves that failed in execution since the last one that succeeded (the world is unchanged
  // since), oldest first; null or empty: none.
  const std::vector<FailedMove>* failed_moves = nullptr;
  // The executor's judgement of the robot's moves (Executor::feasibility); null: any move.
  MoveFeasibility* feasibility = nullptr;
};

// Seconds spent in each part of one decision (zero where a policy has no such part). `total` is
// the whole decision; the episode runner adds the perception time to it.
struct DecisionTiming {
  double perception = 0, encoder = 0, proposals = 0, collision = 0, goal = 0, total = 0;
  // GEMM work of the network stages (autograd's process-wide FLOP counter, so only meaningful
  // with one planner running: `nerp bench plan`'s arithmetic limit), GFLOP.
  double encoder_gflop = 0, proposals_gflop = 0, collision_gflop = 0, goal_gflop = 0;
};

struct Decision {
  bool stop = false;  // the policy thinks the scene matches the target (no action)
  int node = -1;      // perceived node to move (perception policies), else -1
  int object = -1;    // scene object to move; -1: the runner takes perceived->node_object[node]
  Vec3 delta = Vec3::Zero();  // translation, table frame, metres (teleport settles z)
  bool to_goal = false;       // the policy's belief: goal move (true) or storage move
  double goal_score = -1;     // r_Ψ probability of the chosen δ, -1 when not computed
  // Algorithm 1 lines 34-38 (empty for baselines without them):
  Mat placement_points;   // (M, 3) X_B^i: placement centroids near p_best, table frame
  RowVec placement_cost;  // (M) their cost (distance to p_best, metres)
  // The chosen step's proposals, for pictures and tests:
  Mat proposals;  // (B, 3) δ proposals of the executed rollout's first step
  // (B) 0 accepted, 1 rejected (collision, off the table, failed before), 2 rejected because
  // the robot cannot make the move (robot_aware)
  std::vector<std::uint8_t> rejected;
  RowVec proposal_scores;     // (B) goal-net probability, -1 where rejected
  double rollout_error = -1;  // e at the end of the chosen rollout, -1 when not planned
  int rollouts = 0;
  int rollout_steps = 0;  // length of the chosen rollout (imagined steps)
  // The chosen rollout's steps after the first (the planner's imagined rest of the plan); empty
  // for baselines and fallbacks.
  struct ImaginedStep {
    int node = -1;
    Vec3 delta = Vec3::Zero();  // table frame
    double goal_score = -1;     // r_Psi of the step's δ, -1 when not scored
    double error = 0;           // e after it
  };
  std::vector<ImaginedStep> imagined;
  std::string reason;  // why there is no action (stop, or every proposal rejected)
  // A storage move from the planner's storage search instead of a δ-proposal: found after the
  // rollouts found none (planner.storage_fallback), or the winning rollout's first step
  // (planner.rollout_storage; proposals is then that one move); `reason` then says which.
  bool fallback = false;
  // Robot-aware planning (planner.robot_aware with an executor that judges its moves): the
  // perceived nodes that no grasp can take; the planner plans around them.
  std::vector<int> ungraspable;
  DecisionTiming timing;
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // false: the runner may skip perception (the model-based expert).
  virtual bool uses_perception() const { return true; }
  // requires: ctx fields the policy needs are set. Deterministic given rng's state.
  virtual Decision decide(const DecisionContext& ctx, Rng& rng) = 0;
};

// What to carry out: the object and its planned translation, and what the planner saw and chose
// (a robot executor grasps from the observed cloud and places at the lowest-cost feasible
// placement point of Algorithm 1 lines 34-38; the teleport executor needs only the first two).
struct ExecutionRequest {
  int world_id = 0;                      // the true object (World id)
  Vec3 delta = Vec3::Zero();             // planned translation, table frame, metres
  const Decision* decision = nullptr;    // placement points and cost map; null for none
  const Perceived* perceived = nullptr;  // this decision's view; null for the model-based expert
  int node = -1;                         // perceived node of the object, -1 when unknown
  // The executor's random stream (grasp restarts, MPPI noise): the episode's, split per action,
  // so results do not depend on which worker ran the episode. null: the executor's own.
  Rng* rng = nullptr;
};

struct ExecutionResult {
  bool ok = false;      // false: failed execution; the runner gives the horizon back
  std::string failure;  // why, when !ok (e.g. "interpenetrates object 3", "off the table")
  // The failure's category for the evaluation's breakdown (kNone when ok): teleport kPlacement;
  // panda kNoGrasp, kNoIk, kCollision, kTimeout, kPlacement. The episode runner adds kNoAction
  // and kNoObject for decisions it could not hand to an executor (plan/outcome.h).
  FailureMode mode = FailureMode::kNone;
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  // Moves World object `request.world_id` by about `request.delta` (table frame). On failure
  // the world is left in a valid state: as before the call, or with the object dropped where
  // the failure left it (a robot's drop), never interpenetrating.
  virtual ExecutionResult execute(sim::World& world, const ExecutionRequest& request) = 0;
  // What this executor can do, for robot-aware planning; null: every move (teleport).
  virtual MoveFeasibility* feasibility() { return nullptr; }
};

}  // namespace nerp::plan
