#include "plan/baseline_heuristic.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "core/error.h"
#include "graph/scene_graph.h"
#include "plan/storage_search.h"

namespace nerp::plan {
namespace {

Vec3 current_centroid(const Mat& nodes, const Mat& offsets, int j) {
  return nodes.row(j).head<3>().transpose() + offsets.row(j).transpose();
}

}  // namespace

HeuristicParams HeuristicParams::from_config(const Config& c) {
  HeuristicParams p;
  p.goal_tolerance = c.get_double("goal_tolerance", p.goal_tolerance, 1e-5, 0.5);
  p.storage_candidates = c.get_int("storage_candidates", p.storage_candidates, 1, 65536);
  p.storage_rounds = c.get_int("storage_rounds", p.storage_rounds, 1, 1000);
  p.collision_threshold = c.get_double("collision_threshold", p.collision_threshold, 0, 1);
  p.collision_margin = c.get_double("collision_margin", p.collision_margin, 0, 1);
  p.table_margin = c.get_double("table_margin", p.table_margin, -1, 1);
  if (c.has("failed_move_radius"))
    p.failed_move_radius = c.get_double("failed_move_radius", p.failed_move_radius, 0.0, 10.0);
  if (c.has("no_action_retry")) p.no_action_retry = c.get_bool("no_action_retry", false);
  return p;
}

CloudGapPairModel::CloudGapPairModel(double gap, int points) : gap_(gap), points_(points) {
  NERP_CHECK(gap >= 0 && points >= 1, "CloudGapPairModel: expected gap >= 0 and points >= 1");
}

std::vector<float> CloudGapPairModel::probabilities(const std::vector<CloudPair>& pairs,
                                                    Rng&) const {
  std::vector<float> out(pairs.size(), 0.0f);
  const float gap2 = static_cast<float>(gap_ * gap_);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Mat& a = pairs[k].moved;  // (P0, 3)
    const Mat& b = pairs[k].other;  // (P1, 3)
    bool hit = false;
    for (Index r = 0; r < a.rows() && !hit; ++r) {
      const auto d2 =
          ((b.col(0).array() - a(r, 0)).square() + (b.col(1).array() - a(r, 1)).square());
      hit = d2.minCoeff() < gap2;
    }
    out[k] = hit ? 1.0f : 0.0f;
  }
  return out;
}

MoveFilter failed_move_filter(const HeuristicParams& p, const DecisionContext& ctx,
                              const Mat& nodes) {
  if (p.failed_move_radius <= 0 || !ctx.failed_moves || ctx.failed_moves->empty()) return {};
  return [&p, &ctx, &nodes](int node, const Vec3& delta) {
    return repeats_failed_move(ctx.failed_moves, nodes.block<1, 3>(node, 0).transpose(), delta,
                               p.failed_move_radius);
  };
}

double imagined_error(const Mat& nodes, const Mat& offsets) {
  double e = 0;
  for (Index j = 0; j < nodes.rows(); ++j) e += graph::planar_offset(nodes, j, offsets.row(j));
  return e;
}

std::optional<HeuristicStep> heuristic_step(const Mat& nodes, const Mat& offsets, int i,
                                            const CollisionChecker& checker,
                                            const sim::TableSpec& table, const HeuristicParams& p,
                                            Rng& rng, CollisionStats* stats,
                                            const MoveFilter& refuse) {
  const int n = static_cast<int>(nodes.rows());
  NERP_CHECK_SHAPE(
      nodes.cols() == 6 && offsets.rows() == n && offsets.cols() == 3 && checker.num_nodes() == n,
      "heuristic_step: nodes " + shape_str(nodes) + ", offsets " + shape_str(offsets) +
          ", checker of " + std::to_string(checker.num_nodes()) +
          " nodes; expected (n, 6), (n, 3), n");
  NERP_CHECK(i >= 0 && i < n,
             "heuristic_step: node " + std::to_string(i) + " of " + std::to_string(n));
  Vec3 to_goal = nodes.row(i).tail<3>().transpose() - current_centroid(nodes, offsets, i);
  to_goal.z() = 0;  // the executor settles the object on the table
  const Vec3 goal_offset = offsets.row(i).transpose() + to_goal;

  // Occupants of i's target: one query per other node, each alone in the scene.
  std::vector<Mat> alone;
  std::vector<int> others;
  for (int j = 0; j < n; ++j)
    if (j != i) {
      others.push_back(j);
      alone.push_back(only_node(offsets, j, offsets.row(j).transpose()));
    }
  std::vector<CollisionChecker::Query> queries;
  for (std::size_t k = 0; k < others.size(); ++k) queries.push_back({i, goal_offset, &alone[k]});
  const std::vector<std::uint8_t> hit = checker.collides(queries, rng, stats);
  std::vector<int> occupants;
  for (std::size_t k = 0; k < others.size(); ++k)
    if (hit[k]) occupants.push_back(others[k]);
  if (occupants.empty()) {
    if (refuse && refuse(i, to_goal)) return std::nullopt;
    return HeuristicStep{i, to_goal, true};
  }

  // Storage for a random occupant j: clear of everything where it stands and of i at its
  // target.
  const int j = occupants[rng.below(occupants.size())];
  const Mat i_at_goal = only_node(offsets, i, goal_offset);
  const std::optional<Vec3> d = find_storage(
      nodes, offsets, j, {&offsets, &i_at_goal}, checker, table,
      {p.storage_candidates, p.storage_rounds}, rng, stats,
      refuse ? std::function<bool(const Vec3&)>([&](const Vec3& delta) { return refuse(j, delta); })
             : std::function<bool(const Vec3&)>());
  if (!d) return std::nullopt;
  return HeuristicStep{j, *d, false};
}

HeuristicPolicy::HeuristicPolicy(const HeuristicParams& params, const PairCollisionModel* collision)
    : params_(params),
      checker_(collision, params.collision_threshold, params.collision_margin,
               params.table_margin) {}

Decision HeuristicPolicy::decide(const DecisionContext& ctx, Rng& rng) {
  const auto t0 = std::chrono::steady_clock::now();
  NERP_CHECK(ctx.perceived && ctx.table,
             "heuristic policy: the decision context needs the perceived scene and the table");
  const Perceived& per = *ctx.perceived;
  const Mat& nodes = per.graph.nodes;  // (n, 6)
  const int n = per.num_nodes();
  if (ctx.step == 0) picked_target_.reset();
  Decision d;
  auto finish = [&](Decision out) {
    out.timing.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  std::vector<int> pending;
  for (int k = 0; k < n; ++k)
    if (graph::planar_offset(nodes, k) > params_.goal_tolerance) pending.push_back(k);
  if (pending.empty()) {
    d.stop = true;
    d.reason = n == 0 ? "no object perceived" : "every object within goal_tolerance";
    return finish(d);
  }
  checker_.set_scene(per.clouds, *ctx.table, rng);
  const Mat offsets = Mat::Zero(n, 3);
  CollisionStats stats;
  // The remembered object is the pending node whose target centroid is nearest to it (the
  // target view does not change, so its p_T does not either).
  int i = -1;
  if (picked_target_) {
    float best = 0.02f;  // metres; farther means the object is no longer perceived
    for (const int k : pending) {
      const float dist = (nodes.row(k).tail<3>().transpose() - *picked_target_).norm();
      if (dist < best) best = dist, i = k;
    }
  }
  const MoveFilter refuse = failed_move_filter(params_, ctx, nodes);
  while (!pending.empty()) {
    if (i < 0) i = pending[rng.below(pending.size())];
    const std::optional<HeuristicStep> step =
        heuristic_step(nodes, offsets, i, checker_, *ctx.table, params_, rng, &stats, refuse);
    if (step) {
      if (step->to_goal)
        picked_target_.reset();
      else
        picked_target_ = nodes.row(i).tail<3>().transpose();
      d.node = step->node;
      d.delta = step->delta;
      d.to_goal = step->to_goal;
      d.timing.collision = stats.seconds;
      return finish(d);
    }
    pending.erase(std::find(pending.begin(), pending.end(), i));
    i = -1;
  }
  picked_target_.reset();
  d.reason = "no storage placement survived for any occupant";
  d.timing.collision = stats.seconds;
  d.stop = !params_.no_action_retry;  // else no action (node -1): the runner asks again
  return finish(d);
}

}  // namespace nerp::plan
