#pragma once
// Settings of the NeRP planner (Algorithm 1) and its ablation switches, read from the `planner`
// section of configs/plan/nerp.yaml. Every key has a type and a range; the caller runs
// Config::check_unknown_keys() after all components have read theirs. A whole plan config
// (planner, episode and executor sections) is plan/plan_settings.h.
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"

namespace nerp::plan {

enum class SelectorMode { kModel, kRandom };              // h_Φ, or a random node not at its goal
enum class GoalMode { kModel, kRandom };                  // r_Ψ, or a random collision-free δ
enum class ProposalMode { kStochastic, kDeterministic };  // dropout on at planning time, or off
enum class CollisionMode { kNet, kNone };                 // u_ξ, or no collision check (tests)
enum class RobotAware { kOff, kGrasp, kFull };            // planner.robot_aware: off | grasp | full
// Which proposals go to the collision net: all of them (Algorithm 1 as written), or the best
// by goal score first, in rounds of `collision_chunk`, until one is collision-free. Both pick
// the same δ (the best collision-free one, up to the net's random input subsample of borderline
// pairs); best_first checks far fewer pairs. The executed
// step's proposals are always checked in full (for the placement points and the pictures).
enum class CollisionCheck { kAll, kBestFirst };

struct PlannerConfig {
  int n_rollouts = 4;             // imagined action sequences per decision
  int num_proposals = 16;         // B: δ proposals per step (replicas of z_i)
  double stop_tolerance = 0.003;  // metres: stop when every node's observed error is below it
  SelectorMode selector = SelectorMode::kModel;
  GoalMode goal = GoalMode::kModel;
  ProposalMode proposals = ProposalMode::kStochastic;
  CollisionMode collision = CollisionMode::kNet;
  CollisionCheck collision_check = CollisionCheck::kBestFirst;
  int collision_chunk = 2;  // best_first: proposals per rollout per round
  // ε: collision probability above which a δ is rejected. Low because the clouds are partial:
  // at 0.5 the trained net let through placements against an object's unseen side.
  double collision_threshold = 0.15;
  // Pairs whose clouds' bounding boxes, grown by this, do not overlap cannot collide and skip
  // the net. Observed clouds are partial (the far side is unseen), hence a margin.
  double collision_margin = 0.02;
  int collision_points = 0;        // points per collision-net input; 0 = the net's training value
  double table_margin = 0.005;     // a moved cloud's footprint must stay this far inside the edge
  int resample_tries = 3;          // when every proposal is rejected: draw node and δ again
  int placement_k = 8;             // Algorithm 1 line 37: k nearest placements to p_best ...
  double placement_radius = 0.05;  // ... within this ball (metres)
  // Not in the paper: a proposed δ that lands within this radius of the node's (imagined) target
  // p_T - p_t becomes p_T - p_t (dz = 0), in every rollout step and before the collision and goal
  // checks, so the executed move is the one that was checked and the rollouts see that small
  // corrections are exact. 0 = off (the paper's planner). Works around the δ-proposal's ~cm
  // imprecision.
  double goal_snap_radius = 0;
  // Not in the paper: the selector's multinomial leaves out nodes whose observed error is below
  // stop_tolerance (the expert it imitates never moves an object that is at its goal, so its
  // scores for such nodes are out of distribution). false = Mult(ρ) over every node.
  bool skip_nodes_at_goal = false;
  // Not in the paper: a move that failed in execution (placement interpenetrated) since the
  // scene last changed is not proposed again: in the real step (rollout step 0) a proposal
  // for the same object (its node within 2 cm of where it was) that lands within this radius
  // of the failed destination is rejected like an off-table one. The world is as it was after
  // a failed execution, so the same move would fail again and spend another try. 0 = off.
  double failed_move_radius = 0;
  // Not in the paper: when every proposal of every rollout's first step was rejected (off the
  // table, colliding, failed before), the real step falls back to a storage move instead of no
  // action: the nodes not at their goal, in the selector's order, each get a storage search
  // (plan/storage_search.h) for a spot free where everything stands now and clear of every
  // other node's target; the first node with a free spot is moved there. The δ-proposal net
  // mostly proposes the goal move (the expert's storage moves are rare in its data), so when
  // two goals are mutually occupied all its proposals can collide. false = no action (the
  // paper's planner: a failed execution).
  bool storage_fallback = false;
  int storage_candidates = 32;  // spots per batched storage query
  int storage_rounds = 4;       // queries per node before the next node is tried
  // Not in the paper: the same storage search inside the rollouts. A rollout step whose every
  // proposal was rejected stores a node of that rollout's imagined scene (the selector's order,
  // clear of the other pending nodes' targets) instead of ending the rollout, so a rollout
  // that starts by storing an occupant can be compared with the others by its final e. In a
  // cycle of occupied goals (A on B's target, B on C's, C on A's) every goal move collides; the
  // only rollouts that survived were small nudges of one node toward its blocked goal, chosen
  // again and again until the budget ran out. false = the rollout ends there (the paper).
  bool rollout_storage = false;
  // Not in the paper (issue 19): plan for the robot that executes. With an executor that judges
  // its moves (Executor::feasibility: the Panda): kGrasp: nodes no grasp of their observed
  // cloud can take are reported and not selected (the planner plans around them instead of
  // trying them until the failure budget ends the episode); kFull: also every rollout step's
  // proposal the robot cannot make (the pick or the place out of the arm's reach, the hand's
  // descent blocked) is rejected like a colliding one, and storage spots are searched where
  // the arm can place. No effect with the teleport executor.
  RobotAware robot_aware = RobotAware::kOff;
  // GEMM threads (0 = all cores). 1 by default: the planner's GEMMs have tens of rows, where
  // OpenMP's barriers cost more than a second core gains, and far more on a busy machine
  // (docs/design.md §13).
  int threads = 1;

  // Keys as the fields (selector: model|random, goal: model|random, proposals:
  // stochastic|deterministic, collision: net|none, collision_check: all|best_first).
  // Throws nerp::Error naming the file and key.
  static PlannerConfig from_config(const Config& section);
  std::string summary() const;  // one line for logs
};

// Algorithm 1 as the paper gives it ("paper mode", an eval method's `mode: paper`): the
// overrides that turn off the six switches that are not in the paper, four of the planner
// section (goal snap, skipping nodes at goal, failed-move memory, storage fallback) and two of
// the episode's perception (top node positions, view registration). One list, so that every
// paper-mode row means the same planner.
struct PaperMode {
  static const std::vector<std::string>& planner_overrides();  // relative to `planner`
  static const std::vector<std::string>& episode_overrides();  // relative to `episode`
};

}  // namespace nerp::plan
