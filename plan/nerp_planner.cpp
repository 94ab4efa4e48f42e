#include "plan/nerp_planner.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "nn/graph_batch.h"
#include "plan/nerp_rollouts.h"
#include "plan/placement.h"

namespace nerp::plan {
namespace {

using detail::add_since;
using detail::Attempt;
using detail::Clock;
using detail::FailedMoves;
using detail::Rollout;
using detail::since;
using detail::Stamp;
using detail::stamp;

// Segments without a node (seen now, unmatched in the target view: e.g. hidden there) are
// obstacles: the planner cannot move them, but they still block placements.
std::vector<Mat> obstacles_of(const Perceived& per) {
  std::vector<Mat> obstacles;
  for (const int c : per.alignment.unmatched_current)
    if (c >= 0 && c < static_cast<int>(per.current_segments.size()) &&
        per.current_segments[static_cast<std::size_t>(c)].size() > 0)
      obstacles.push_back(per.current_segments[static_cast<std::size_t>(c)].points);
  return obstacles;
}

// The executed step's proposals for the Decision: d.proposals (B, 3), d.rejected (B),
// d.proposal_scores (B, -1 where rejected). Returns the accepted proposals' indices.
//   requires: every on-table proposal of `first` collision-checked.
std::vector<int> report_proposals(const Attempt& first, Decision& d) {
  const auto B = static_cast<int>(first.deltas.rows());
  d.proposals = first.deltas;
  d.rejected.resize(static_cast<std::size_t>(B));
  d.proposal_scores = RowVec::Constant(B, -1.0f);
  std::vector<int> accepted;
  for (int b = 0; b < B; ++b) {
    const auto k = static_cast<std::size_t>(b);
    const bool rejected = first.off_table[k] || first.collides[k];
    d.rejected[k] = !first.infeasible.empty() && first.infeasible[k] ? 2 : rejected ? 1 : 0;
    if (rejected) continue;
    d.proposal_scores(b) = first.scores(b);
    accepted.push_back(b);
  }
  return accepted;
}

// Lines 34-35 and the Decision's record of the chosen rollout: the first step's node and δ
// (p_best = p_t + δ), r_Ψ's belief, and whether it was a rollout-storage move.
void take_first_step(const Attempt& first, const Rollout& chosen, bool goal_net, Decision& d) {
  d.node = first.node;
  d.delta = first.deltas.row(first.pick).transpose();
  d.goal_score = goal_net && !first.storage ? first.scores(first.pick) : -1.0;
  d.to_goal = goal_net && d.goal_score > 0.5;
  d.fallback = first.storage;
  d.rollout_error = chosen.error;
  d.rollout_steps = static_cast<int>(chosen.steps.size());
  for (std::size_t k = 1; k < chosen.steps.size(); ++k)
    d.imagined.push_back({chosen.steps[k].node, chosen.steps[k].delta, chosen.steps[k].score,
                          chosen.steps[k].error});
}

// Lines 36-38: X_all = p_t + δ of every accepted proposal (x, y, z), the placement_k nearest
// to p_best within placement_radius, cost = distance.
//   requires: d.node == first.node, d.delta set.
void place(const PlannerConfig& config, const Perceived& per, const Attempt& first,
           const std::vector<int>& accepted, Decision& d) {
  const Vec3 p_now = per.graph.nodes.block<1, 3>(first.node, 0).transpose();
  Mat all(static_cast<Index>(accepted.size()), 3);  // (M, 3)
  for (std::size_t m = 0; m < accepted.size(); ++m)
    all.row(static_cast<Index>(m)) =
        (p_now + first.deltas.row(accepted[m]).transpose()).transpose();
  const PlacementMap map =
      placement_map(p_now + d.delta, all, config.placement_k, config.placement_radius);
  d.placement_points = map.points;
  d.placement_cost = map.cost;
}

}  // namespace

const char* NerpPlanner::outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kNoNode:
      return "no object perceived";
    case Outcome::kAtGoal:
      return "every node within the stop tolerance";
    case Outcome::kBeyondRobot:
      return "every node the robot can grasp within the stop tolerance; no grasp takes the others";
    case Outcome::kMove:
      return "";
    case Outcome::kRolloutStorage:
      return "rollout storage: the winning rollout stored this node where every proposal of "
             "its first step was rejected";
    case Outcome::kStorageFallback:
      return "storage fallback";
    case Outcome::kNoMove:
      return "every proposal was rejected (off the table, colliding or failed before)";
  }
  return "";
}

std::string NerpPlanner::reason(Outcome o) const {
  if (o != Outcome::kNoMove && o != Outcome::kStorageFallback) return outcome_name(o);
  std::string why = std::string(outcome_name(Outcome::kNoMove)) + " in " +
                    std::to_string(config_.resample_tries) + " tries of " +
                    std::to_string(config_.n_rollouts) + " rollouts";
  if (o == Outcome::kStorageFallback) why += std::string("; ") + outcome_name(o);
  return why;
}

NerpPlanner::NerpPlanner(const PlannerConfig& config, const PlannerModel& model,
                         const PairCollisionModel* collision)
    : config_(config),
      model_(model),
      checker_(config.collision == CollisionMode::kNet ? collision : nullptr,
               config.collision_threshold, config.collision_margin, config.table_margin) {
  NERP_CHECK(config.collision == CollisionMode::kNone || collision,
             "NerpPlanner: planner.collision is 'net' but no collision net was given (use "
             "--collision RUN, or planner.collision=none)");
}

std::string NerpPlanner::name() const {
  std::vector<std::string> ablations;
  if (config_.selector == SelectorMode::kRandom) ablations.push_back("selector=random");
  if (config_.goal == GoalMode::kRandom) ablations.push_back("goal=random");
  if (config_.proposals == ProposalMode::kDeterministic)
    ablations.push_back("proposals=deterministic");
  if (config_.collision == CollisionMode::kNone) ablations.push_back("collision=none");
  std::string out = "nerp";
  for (std::size_t i = 0; i < ablations.size(); ++i)
    out += (i ? "," : "[") + ablations[i] + (i + 1 == ablations.size() ? "]" : "");
  return out;
}

Decision NerpPlanner::decide(const DecisionContext& ctx, Rng& rng) {
  const auto t_start = Clock::now();
  Decision d;
  const Outcome o = plan(ctx, rng, d);
  d.stop = o == Outcome::kNoNode || o == Outcome::kAtGoal || o == Outcome::kBeyondRobot;
  d.reason = reason(o);
  d.timing.total = since(t_start);
  return d;
}

NerpPlanner::Outcome NerpPlanner::plan(const DecisionContext& ctx, Rng& rng, Decision& d) {
  NERP_CHECK(ctx.perceived, "NerpPlanner: the decision context has no perception");
  NERP_CHECK(ctx.table, "NerpPlanner: the decision context has no table");
  const Perceived& per = *ctx.perceived;
  if (const std::optional<Outcome> stop = stop_check(per)) return *stop;

  Rng r(rng.next_u64());  // this decision's stream: node draws, dropout masks, storage spots
  // The collision net's input subsamples draw from their own stream, so that how many pairs
  // are checked (all or best_first) does not change the proposals.
  Rng coll = r.split("collision");
  // Line 8: the observed clouds are the backup copy every rollout is displaced from.
  checker_.set_scene(per.clouds, *ctx.table, coll, obstacles_of(per));
  const FailedMoves failed(per.graph.nodes, ctx.failed_moves, config_.failed_move_radius);
  // robot_aware: what the executor's robot can do, judged once per decision from this view.
  MoveFeasibility* feasibility =
      config_.robot_aware != RobotAware::kOff ? ctx.feasibility : nullptr;
  if (feasibility) {
    feasibility->prepare(per, *ctx.table);
    for (int i = 0; i < per.num_nodes(); ++i)
      if (!feasibility->graspable(i)) d.ungraspable.push_back(i);
    const std::vector<double> e = detail::node_errors(per.graph.nodes);
    bool left = false;  // a node the robot can take is not at its goal
    for (int i = 0; i < per.num_nodes(); ++i)
      left = left || (feasibility->graspable(i) &&
                      e[static_cast<std::size_t>(i)] >= config_.stop_tolerance);
    if (!left) return Outcome::kBeyondRobot;
  }
  const detail::RobotMoves robot(feasibility, config_.robot_aware == RobotAware::kFull);
  detail::RolloutSearch search(config_, model_, checker_, stats_, per, *ctx.table, failed, robot,
                               std::max(1, ctx.horizon_left), r, coll, d.timing);
  search.run();                    // lines 9-31
  const int best = search.best();  // line 32
  d.rollouts = config_.n_rollouts;
  const Rollout& chosen = search.rollout(std::max(best, 0));
  Attempt first = chosen.first;  // copy: its checks are completed here
  check_in_full(first, coll, d.timing);
  const std::vector<int> accepted = report_proposals(first, d);
  if (best < 0) return no_rollout_move(per, *ctx.table, r, failed, robot, d);
  take_first_step(first, chosen, config_.goal == GoalMode::kModel, d);
  place(config_, per, first, accepted, d);
  return first.storage ? Outcome::kRolloutStorage : Outcome::kMove;
}

std::optional<NerpPlanner::Outcome> NerpPlanner::stop_check(const Perceived& per) const {
  const int n = per.num_nodes();
  if (n == 0) return Outcome::kNoNode;
  NERP_CHECK(n <= nn::GraphBatch::kMaxObjects,
             "NerpPlanner: the scene graph has " + std::to_string(n) +
                 " nodes, the model supports at most " +
                 std::to_string(nn::GraphBatch::kMaxObjects) + " objects");
  NERP_CHECK(static_cast<int>(per.clouds.size()) == n,
             "NerpPlanner: " + std::to_string(per.clouds.size()) + " node clouds for " +
                 std::to_string(n) + " nodes");
  if (detail::max_of(detail::node_errors(per.graph.nodes)) < config_.stop_tolerance)
    return Outcome::kAtGoal;
  return std::nullopt;
}

void NerpPlanner::check_in_full(Attempt& first, Rng& coll, DecisionTiming& tm) {
  const Stamp t0 = stamp();
  std::vector<CollisionChecker::Query> queries;
  std::vector<int> which;
  const Mat no_offsets = Mat::Zero(checker_.num_nodes(), 3);
  for (int b = 0; b < first.deltas.rows(); ++b)
    if (!first.off_table[static_cast<std::size_t>(b)] &&
        first.collides[static_cast<std::size_t>(b)] < 0) {
      queries.push_back({first.node, Vec3(first.deltas.row(b).transpose()), &no_offsets});
      which.push_back(b);
    }
  const std::vector<std::uint8_t> hit = checker_.collides(queries, coll, &stats_);
  for (std::size_t q = 0; q < queries.size(); ++q)
    first.collides[static_cast<std::size_t>(which[q])] = static_cast<std::int8_t>(hit[q]);
  add_since(t0, tm.collision, tm.collision_gflop);
}

NerpPlanner::Outcome NerpPlanner::no_rollout_move(const Perceived& per, const sim::TableSpec& table,
                                                  Rng& r, const FailedMoves& failed,
                                                  const detail::RobotMoves& robot, Decision& d) {
  d.node = -1;
  if (!config_.storage_fallback) return Outcome::kNoMove;
  const Stamp t0 = stamp();
  const std::optional<std::pair<int, Vec3>> f = storage_fallback(per, table, r, failed, robot);
  add_since(t0, d.timing.collision, d.timing.collision_gflop);
  if (!f) return Outcome::kNoMove;
  d.node = f->first;
  d.delta = f->second;
  d.fallback = true;
  d.placement_points = (per.graph.nodes.block<1, 3>(d.node, 0) + d.delta.transpose());
  d.placement_cost = RowVec::Zero(1);
  return Outcome::kStorageFallback;
}

std::optional<std::pair<int, Vec3>> NerpPlanner::storage_fallback(const Perceived& per,
                                                                  const sim::TableSpec& table,
                                                                  Rng& rng,
                                                                  const FailedMoves& failed,
                                                                  const detail::RobotMoves& robot) {
  const Mat& nodes = per.graph.nodes;  // (n, 6)
  std::vector<int> pending =
      detail::nodes_not_at_goal(detail::node_errors(nodes), config_.stop_tolerance);
  // The selector's order (its scores of the observed graph), or a random one.
  if (config_.selector == SelectorMode::kModel) {
    const Mat logits = model_.selector_logits(model_.encode(nodes, 1, per.graph.radius));  // (n, 1)
    std::stable_sort(pending.begin(), pending.end(),
                     [&](int a, int b) { return logits(a, 0) > logits(b, 0); });
  } else {
    rng.shuffle(pending);
  }
  const Mat now = Mat::Zero(nodes.rows(), 3);
  const StorageSearch search{config_.storage_candidates, config_.storage_rounds};
  for (const int i : pending) {
    if (!robot.graspable(i)) continue;
    const std::optional<Vec3> d = detail::storage_move(
        checker_, stats_, nodes, nodes, now, i, pending, table, search, rng,
        [&](const Vec3& v) { return failed.refuses(i, v) || !robot.can(i, v, now); });
    if (d) return std::make_pair(i, *d);
  }
  return std::nullopt;
}

}  // namespace nerp::plan
