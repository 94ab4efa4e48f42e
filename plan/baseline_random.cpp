#include "plan/baseline_random.h"

#include <algorithm>
#include <chrono>

#include "core/error.h"
#include "graph/scene_graph.h"

namespace nerp::plan {

RandomRolloutParams RandomRolloutParams::from_config(const Config& c) {
  RandomRolloutParams p;
  p.n_rollouts = c.get_int("n_rollouts", p.n_rollouts, 1, 1024);
  p.heuristic = HeuristicParams::from_config(c);
  return p;
}

RandomRolloutPolicy::RandomRolloutPolicy(const RandomRolloutParams& params,
                                         const PairCollisionModel* collision)
    : params_(params),
      checker_(collision, params.heuristic.collision_threshold, params.heuristic.collision_margin,
               params.heuristic.table_margin) {}

namespace {

struct Rollout {
  std::optional<HeuristicStep> first;
  int steps = 0;
  double error = 0;  // e after the last step
};

}  // namespace

Decision RandomRolloutPolicy::decide(const DecisionContext& ctx, Rng& rng) {
  const auto t0 = std::chrono::steady_clock::now();
  NERP_CHECK(ctx.perceived && ctx.table,
             "random policy: the decision context needs the perceived scene and the table");
  const Perceived& per = *ctx.perceived;
  const Mat& nodes = per.graph.nodes;  // (n, 6)
  const int n = per.num_nodes();
  const HeuristicParams& hp = params_.heuristic;
  Decision d;
  auto finish = [&](Decision out) {
    out.timing.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  auto pending_of = [&](const Mat& offsets) {  // offsets (n, 3)
    std::vector<int> p;
    for (int k = 0; k < n; ++k)
      if (graph::planar_offset(nodes, k, offsets.row(k)) > hp.goal_tolerance) p.push_back(k);
    return p;
  };
  if (pending_of(Mat::Zero(n, 3)).empty()) {
    d.stop = true;
    d.reason = n == 0 ? "no object perceived" : "every object within goal_tolerance";
    return finish(d);
  }
  checker_.set_scene(per.clouds, *ctx.table, rng);
  CollisionStats stats;
  const int horizon = std::max(1, ctx.horizon_left);
  const MoveFilter refuse = failed_move_filter(hp, ctx, nodes);  // the real step only
  std::vector<Rollout> rollouts(static_cast<std::size_t>(params_.n_rollouts));
  for (Rollout& r : rollouts) {
    Mat offsets = Mat::Zero(n, 3);
    for (int t = 0; t < horizon; ++t) {
      std::vector<int> pending = pending_of(offsets);
      std::optional<HeuristicStep> step;
      // A random object; one whose goal cannot be freed is dropped for this step.
      while (!step && !pending.empty()) {
        const std::size_t k = rng.below(pending.size());
        step = heuristic_step(nodes, offsets, pending[k], checker_, *ctx.table, hp, rng, &stats,
                              t == 0 ? refuse : MoveFilter());
        if (!step) pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(k));
      }
      if (!step) break;
      if (!r.first) r.first = step;
      offsets.row(step->node) += step->delta.transpose();
      ++r.steps;
    }
    r.error = imagined_error(nodes, offsets);
  }
  const auto best =
      std::min_element(rollouts.begin(), rollouts.end(), [](const Rollout& a, const Rollout& b) {
        if (a.first.has_value() != b.first.has_value()) return a.first.has_value();
        if (a.error != b.error) return a.error < b.error;
        return a.steps < b.steps;
      });
  d.rollouts = params_.n_rollouts;
  d.timing.collision = stats.seconds;
  if (!best->first) {
    d.stop = !hp.no_action_retry;  // else no action (node -1): the runner asks again
    d.reason = "no rollout found a move (no storage placement survived)";
    return finish(d);
  }
  d.node = best->first->node;
  d.delta = best->first->delta;
  d.to_goal = best->first->to_goal;
  d.rollout_error = best->error;
  d.rollout_steps = best->steps;
  return finish(d);
}

}  // namespace nerp::plan
