#include "plan/nerp_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "nn/graph_batch.h"
#include "plan/placement.h"
#include "plan/storage_search.h"

namespace nerp::plan {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// nodes (n, 6) -> (n) ||p_t,i - p_T,i||
std::vector<double> node_errors(const Mat& nodes) {
  std::vector<double> e(static_cast<std::size_t>(nodes.rows()));
  for (Index i = 0; i < nodes.rows(); ++i)
    e[static_cast<std::size_t>(i)] = (nodes.block<1, 3>(i, 0) - nodes.block<1, 3>(i, 3)).norm();
  return e;
}
double max_of(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}
double sum_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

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
  std::vector<std::uint8_t> off_table;  // (B)
  std::vector<std::int8_t> collides;    // (B) -1 not checked, 0 free, 1 collides
  std::vector<int> order;               // on-table candidates in checking order
  std::size_t cursor = 0;               // best_first: next candidate to check
  int pick = -1;                        // the chosen proposal, -1 while none is known free
  bool storage = false;                 // rollout_storage: deltas is the one storage move found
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

// i ~ Mult(ρ / Σρ) with ρ = sigmoid(logits); or uniform among nodes not yet at their goal.
// skip_at_goal: ρ of nodes at their goal is set to 0 (unless every node is).
int sample_node(const Mat* logits, Index row0, const std::vector<double>& errors, double tol,
                bool skip_at_goal, Rng& rng) {
  const auto n = static_cast<int>(errors.size());
  std::vector<double> w(errors.size());
  if (logits) {
    for (int i = 0; i < n; ++i) w[i] = 1.0 / (1.0 + std::exp(-double((*logits)(row0 + i, 0))));
    if (skip_at_goal &&
        std::any_of(errors.begin(), errors.end(), [&](double e) { return e > tol; }))
      for (int i = 0; i < n; ++i)
        if (errors[i] <= tol) w[i] = 0;
  } else {
    for (int i = 0; i < n; ++i) w[i] = errors[i] > tol ? 1.0 : 0.0;
  }
  double total = std::accumulate(w.begin(), w.end(), 0.0);
  if (!(total > 0)) {  // every score underflowed, or every node is at its goal
    std::fill(w.begin(), w.end(), 1.0);
    total = n;
  }
  double u = rng.uniform() * total;
  for (int i = 0; i < n; ++i) {
    if (u < w[i]) return i;
    u -= w[i];
  }
  return n - 1;
}

}  // namespace

std::optional<Vec3> NerpPlanner::storage_move(const Mat& observed, const Mat& nodes,
                                              const Mat& offsets, int i,
                                              const std::vector<int>& pending,
                                              const sim::TableSpec& table,
                                              const StorageSearch& search, Rng& rng,
                                              const std::function<bool(const Vec3&)>& reject) {
  // Clear of where everything is, and of each other pending node standing at its target (the
  // executor settles objects: dz = 0). Scenes in `pending`'s order: the checker's draws follow
  // the query order.
  std::vector<Mat> at_goal;
  at_goal.reserve(pending.size());
  for (const int k : pending) {
    if (k == i) continue;
    Vec3 to_goal = (nodes.block<1, 3>(k, 3) - nodes.block<1, 3>(k, 0)).transpose();
    to_goal.z() = 0;
    at_goal.push_back(only_node(offsets, k, offsets.row(k).transpose() + to_goal));
  }
  std::vector<const Mat*> scenes{&offsets};
  for (const Mat& m : at_goal) scenes.push_back(&m);
  return find_storage(observed, offsets, i, scenes, checker_, table, search, rng, &stats_, reject);
}

std::optional<std::pair<int, Vec3>> NerpPlanner::storage_fallback(
    const Perceived& per, const sim::TableSpec& table, Rng& rng,
    const std::function<bool(int, const Vec3&)>& failed_before) {
  const Mat& nodes = per.graph.nodes;  // (n, 6)
  const auto n = static_cast<int>(nodes.rows());
  const std::vector<double> err = node_errors(nodes);
  std::vector<int> pending;
  for (int i = 0; i < n; ++i)
    if (err[static_cast<std::size_t>(i)] >= config_.stop_tolerance) pending.push_back(i);
  // The selector's order (its scores of the observed graph), or a random one.
  if (config_.selector == SelectorMode::kModel) {
    const Mat logits = model_.selector_logits(model_.encode(nodes, 1));  // (n, 1)
    std::stable_sort(pending.begin(), pending.end(),
                     [&](int a, int b) { return logits(a, 0) > logits(b, 0); });
  } else {
    rng.shuffle(pending);
  }
  const Mat now = Mat::Zero(n, 3);
  const StorageSearch search{config_.storage_candidates, config_.storage_rounds};
  for (const int i : pending) {
    const std::optional<Vec3> d = storage_move(nodes, nodes, now, i, pending, table, search, rng,
                                               [&](const Vec3& v) { return failed_before(i, v); });
    if (d) return std::make_pair(i, *d);
  }
  return std::nullopt;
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
  NERP_CHECK(ctx.perceived, "NerpPlanner: the decision context has no perception");
  NERP_CHECK(ctx.table, "NerpPlanner: the decision context has no table");
  const Perceived& per = *ctx.perceived;
  const int n = per.num_nodes();
  Decision d;
  DecisionTiming& tm = d.timing;
  auto finish = [&]() -> Decision {
    tm.total = since(t_start);
    return d;
  };
  if (n == 0) {
    d.stop = true;
    d.reason = "no object perceived";
    return finish();
  }
  NERP_CHECK(n <= nn::GraphBatch::kMaxObjects,
             "NerpPlanner: the scene graph has " + std::to_string(n) +
                 " nodes, the model supports at most " +
                 std::to_string(nn::GraphBatch::kMaxObjects) + " objects");
  NERP_CHECK(static_cast<int>(per.clouds.size()) == n,
             "NerpPlanner: " + std::to_string(per.clouds.size()) + " node clouds for " +
                 std::to_string(n) + " nodes");
  const std::vector<double> err0 = node_errors(per.graph.nodes);
  if (max_of(err0) < config_.stop_tolerance) {
    d.stop = true;
    d.reason = "every node within the stop tolerance";
    return finish();
  }

  const int horizon = std::max(1, ctx.horizon_left);
  const int R = config_.n_rollouts, B = config_.num_proposals;
  const double tol = config_.stop_tolerance;
  const bool stochastic = config_.proposals == ProposalMode::kStochastic;
  const bool goal_net = config_.goal == GoalMode::kModel;
  Rng r(rng.next_u64());  // this decision's stream: node draws, dropout masks
  // The collision net's input subsamples draw from their own stream, so that how many pairs
  // are checked (all or best_first) does not change the proposals.
  Rng coll = r.split("collision");
  // Segments without a node (unmatched: e.g. hidden in the target view) still block placements.
  std::vector<Mat> obstacles;
  for (const int c : per.alignment.unmatched_current)
    if (c >= 0 && c < static_cast<int>(per.current_segments.size()) &&
        per.current_segments[static_cast<std::size_t>(c)].size() > 0)
      obstacles.push_back(per.current_segments[static_cast<std::size_t>(c)].points);
  checker_.set_scene(per.clouds, *ctx.table, coll, obstacles);

  // The real step does not repeat a move that failed since the scene last changed.
  auto failed_before = [&](int node, const Vec3& delta) {
    return repeats_failed_move(ctx.failed_moves, per.graph.nodes.block<1, 3>(node, 0).transpose(),
                               delta, config_.failed_move_radius);
  };

  std::vector<Rollout> ro(static_cast<std::size_t>(R));
  for (Rollout& x : ro) {
    x.nodes = per.graph.nodes;
    x.offsets = Mat::Zero(n, 3);
    x.error = sum_of(err0);
  }

  for (int s = 0; s < horizon; ++s) {
    std::vector<int> active;  // rollout ids still going
    for (int k = 0; k < R; ++k)
      if (!ro[static_cast<std::size_t>(k)].done) active.push_back(k);
    if (active.empty()) break;
    const auto A = static_cast<Index>(active.size());

    // f_Θ over every active rollout's graph in one batch (at step 0 they are all the observed
    // graph, encoded once); z row a * n + i is node i of active rollout a.
    auto t0 = Clock::now();
    Mat z;       // (A * n, hidden)
    Mat logits;  // (A * n, 1)
    if (s == 0) {
      const Mat z0 = model_.encode(per.graph.nodes, 1);
      z = z0.replicate(A, 1);
      if (config_.selector == SelectorMode::kModel)
        logits = model_.selector_logits(z0).replicate(A, 1);
    } else {
      Mat stacked(A * n, 6);
      for (Index a = 0; a < A; ++a)
        stacked.middleRows(a * n, n) = ro[static_cast<std::size_t>(active[a])].nodes;
      z = model_.encode(stacked, static_cast<int>(A));
      if (config_.selector == SelectorMode::kModel) logits = model_.selector_logits(z);
    }
    tm.encoder += since(t0);
    const Index hidden = z.cols();

    std::vector<Index> pending(static_cast<std::size_t>(A));  // indices into `active`
    std::iota(pending.begin(), pending.end(), 0);
    for (int attempt = 0; attempt < config_.resample_tries && !pending.empty(); ++attempt) {
      const auto P = static_cast<Index>(pending.size());
      std::vector<Attempt> at(static_cast<std::size_t>(P));
      Mat zrows(P * B, hidden);  // B replicas of each pending rollout's z_i
      Mat vrows(P * B, 6);       // ... and of its node features V_i (the nets' frame of δ)
      for (Index k = 0; k < P; ++k) {
        const Index a = pending[static_cast<std::size_t>(k)];
        Attempt& x = at[static_cast<std::size_t>(k)];
        x.rollout = active[static_cast<std::size_t>(a)];
        const Rollout& rr = ro[static_cast<std::size_t>(x.rollout)];
        x.node = sample_node(config_.selector == SelectorMode::kModel ? &logits : nullptr, a * n,
                             node_errors(rr.nodes), tol, config_.skip_nodes_at_goal, r);
        zrows.middleRows(k * B, B) = z.row(a * n + x.node).replicate(B, 1);
        vrows.middleRows(k * B, B) = rr.nodes.row(x.node).replicate(B, 1);
      }
      t0 = Clock::now();
      Mat deltas = model_.propose(zrows, vrows, stochastic, r);  // (P * B, 3)
      // Objects stay on the table (the executor settles them): a predicted dz would only make
      // the imagined cloud float or sink into the table. Expert moves have dz = 0.
      deltas.col(2).setZero();
      if (config_.goal_snap_radius > 0)  // before every check, so the checked δ is executed
        for (Index k = 0; k < P; ++k) {
          const Attempt& x = at[static_cast<std::size_t>(k)];
          const Mat& v = ro[static_cast<std::size_t>(x.rollout)].nodes;
          RowVec to_target = v.block<1, 3>(x.node, 3) - v.block<1, 3>(x.node, 0);
          to_target(2) = 0;
          for (Index b = k * B; b < (k + 1) * B; ++b)
            if ((deltas.row(b) - to_target).norm() <= config_.goal_snap_radius)
              deltas.row(b) = to_target;
        }
      tm.proposals += since(t0);
      Mat goal_logit;  // (P * B, 1)
      if (goal_net) {
        t0 = Clock::now();
        goal_logit = model_.goal_logits(zrows, vrows, deltas);
        tm.goal += since(t0);
      }
      for (Index k = 0; k < P; ++k) {
        Attempt& x = at[static_cast<std::size_t>(k)];
        const Rollout& rr = ro[static_cast<std::size_t>(x.rollout)];
        x.deltas = deltas.middleRows(k * B, B);
        x.logits = goal_net ? RowVec(goal_logit.middleRows(k * B, B).transpose())
                            : RowVec::Constant(B, 0.0f);
        x.scores =
            goal_net
                ? RowVec(x.logits.unaryExpr([](float v) { return 1.0f / (1.0f + std::exp(-v)); }))
                : RowVec::Constant(B, -1.0f);
        x.off_table.assign(static_cast<std::size_t>(B), 0);
        x.collides.assign(static_cast<std::size_t>(B), -1);
        for (int b = 0; b < B; ++b) {
          const Vec3 shift = rr.offsets.row(x.node).transpose() + x.deltas.row(b).transpose();
          x.off_table[static_cast<std::size_t>(b)] =
              checker_.on_table(x.node, shift) && !(s == 0 && failed_before(x.node, shift)) ? 0 : 1;
          if (!x.off_table[static_cast<std::size_t>(b)]) x.order.push_back(b);
        }
        if (goal_net)
          std::stable_sort(x.order.begin(), x.order.end(),
                           [&](int u, int v) { return x.logits(u) > x.logits(v); });
        else
          r.shuffle(x.order);  // goal: random -> a random collision-free proposal
      }

      // u_ξ: all on-table candidates at once, or the best ones first in rounds.
      t0 = Clock::now();
      const bool all = config_.collision_check == CollisionCheck::kAll;
      for (bool more = true; more;) {
        std::vector<CollisionChecker::Query> queries;
        std::vector<std::pair<std::size_t, int>> who;  // query -> (attempt, proposal)
        for (std::size_t k = 0; k < at.size(); ++k) {
          Attempt& x = at[k];
          if (x.pick >= 0) continue;
          const Rollout& rr = ro[static_cast<std::size_t>(x.rollout)];
          const std::size_t end =
              all ? x.order.size()
                  : std::min(x.order.size(),
                             x.cursor + static_cast<std::size_t>(config_.collision_chunk));
          for (; x.cursor < end; ++x.cursor) {
            const int b = x.order[x.cursor];
            queries.push_back(
                {x.node, Vec3(rr.offsets.row(x.node).transpose() + x.deltas.row(b).transpose()),
                 &rr.offsets});
            who.emplace_back(k, b);
          }
        }
        if (queries.empty()) break;
        const std::vector<std::uint8_t> hit = checker_.collides(queries, coll, &stats_);
        for (std::size_t q = 0; q < queries.size(); ++q)
          at[who[q].first].collides[static_cast<std::size_t>(who[q].second)] =
              static_cast<std::int8_t>(hit[q]);
        more = false;
        for (Attempt& x : at) {
          // The first free candidate in checking order is the best (or the random) choice.
          for (std::size_t c = 0; c < x.cursor && x.pick < 0; ++c)
            if (x.collides[static_cast<std::size_t>(x.order[c])] == 0) x.pick = x.order[c];
          more = more || (x.pick < 0 && x.cursor < x.order.size());
        }
      }
      tm.collision += since(t0);

      std::vector<Index> still;
      for (Index k = 0; k < P; ++k) {
        Attempt& x = at[static_cast<std::size_t>(k)];
        Rollout& rr = ro[static_cast<std::size_t>(x.rollout)];
        if (s == 0) rr.first = x;
        if (x.pick < 0) {
          still.push_back(pending[static_cast<std::size_t>(k)]);
          continue;
        }
        // Lines 27-29: apply the best δ to V_i and the cloud, then e.
        const Vec3 delta = x.deltas.row(x.pick).transpose();
        rr.nodes.block<1, 3>(x.node, 0) += delta.transpose();
        rr.offsets.row(x.node) += delta.transpose();
        const std::vector<double> e = node_errors(rr.nodes);
        rr.error = sum_of(e);
        rr.steps.push_back({x.node, delta, x.scores(x.pick), rr.error});
        if (max_of(e) < tol || s + 1 == horizon) rr.done = true;
      }
      pending = std::move(still);
    }
    // Every try rejected: this rollout is stuck where it is, or (rollout_storage) stores a
    // node of its selector draw, with one round of the storage search (this runs for every
    // stuck rollout, so it is kept to one batched collision query).
    for (const Index a : pending) {
      Rollout& rr = ro[static_cast<std::size_t>(active[a])];
      rr.done = true;
      if (!config_.rollout_storage) continue;
      const auto t0 = Clock::now();
      const std::vector<double> e0 = node_errors(rr.nodes);
      const int node = sample_node(config_.selector == SelectorMode::kModel ? &logits : nullptr,
                                   a * n, e0, tol, true, r);
      std::vector<int> others;
      for (int k = 0; k < n; ++k)
        if (e0[static_cast<std::size_t>(k)] >= tol) others.push_back(k);
      const std::optional<Vec3> f =
          storage_move(per.graph.nodes, rr.nodes, rr.offsets, node, others, *ctx.table,
                       StorageSearch{config_.storage_candidates, 1}, r,
                       [&](const Vec3& delta) { return s == 0 && failed_before(node, delta); });
      tm.collision += since(t0);
      if (!f) continue;
      const Vec3 delta = *f;
      if (s == 0) {  // the executed step, if this rollout wins: one checked, free proposal
        Attempt& x = rr.first;
        x.node = node;
        x.deltas = delta.transpose();
        x.scores = x.logits = RowVec::Constant(1, -1.0f);
        x.off_table.assign(1, 0);
        x.collides.assign(1, 0);
        x.order.assign(1, 0);
        x.cursor = 1;
        x.pick = 0;
        x.storage = true;
      }
      rr.nodes.block<1, 3>(node, 0) += delta.transpose();
      rr.offsets.row(node) += delta.transpose();
      const std::vector<double> e = node_errors(rr.nodes);
      rr.error = sum_of(e);
      rr.steps.push_back({node, delta, -1.0, rr.error});
      rr.done = max_of(e) < tol || s + 1 == horizon;
    }
  }

  // Line 32: the rollout with the least final error. Rollouts that reached the stop tolerance
  // count as equally good (their errors differ by float noise only) and the shortest wins;
  // among the others, ties go to fewer steps.
  auto solved = [&](const Rollout& x) { return max_of(node_errors(x.nodes)) < tol; };
  auto better = [&](const Rollout& x, const Rollout& y) {
    const bool sx = solved(x), sy = solved(y);
    if (sx != sy) return sx;
    if (sx || x.error == y.error) return x.steps.size() < y.steps.size();
    return x.error < y.error;
  };
  int best = -1;
  for (int k = 0; k < R; ++k) {
    const Rollout& x = ro[static_cast<std::size_t>(k)];
    if (x.steps.empty()) continue;
    if (best < 0 || better(x, ro[static_cast<std::size_t>(best)])) best = k;
  }
  d.rollouts = R;
  const Rollout& chosen = ro[static_cast<std::size_t>(best >= 0 ? best : 0)];
  Attempt first = chosen.first;  // copy: completed below
  // The executed step's proposals are checked in full (pictures, placement points).
  {
    const auto t0 = Clock::now();
    std::vector<CollisionChecker::Query> queries;
    std::vector<int> which;
    const Mat no_offsets = Mat::Zero(n, 3);
    for (int b = 0; b < first.deltas.rows(); ++b)
      if (!first.off_table[static_cast<std::size_t>(b)] &&
          first.collides[static_cast<std::size_t>(b)] < 0) {
        queries.push_back({first.node, Vec3(first.deltas.row(b).transpose()), &no_offsets});
        which.push_back(b);
      }
    const std::vector<std::uint8_t> hit = checker_.collides(queries, coll, &stats_);
    for (std::size_t q = 0; q < queries.size(); ++q)
      first.collides[static_cast<std::size_t>(which[q])] = static_cast<std::int8_t>(hit[q]);
    tm.collision += since(t0);
  }
  d.proposals = first.deltas;
  d.rejected.resize(static_cast<std::size_t>(first.deltas.rows()));
  d.proposal_scores = RowVec::Constant(first.deltas.rows(), -1.0f);
  std::vector<int> accepted;
  for (int b = 0; b < first.deltas.rows(); ++b) {
    const bool rej =
        first.off_table[static_cast<std::size_t>(b)] || first.collides[static_cast<std::size_t>(b)];
    d.rejected[static_cast<std::size_t>(b)] = rej ? 1 : 0;
    if (!rej) {
      d.proposal_scores(b) = first.scores(b);
      accepted.push_back(b);
    }
  }
  if (best < 0) {
    const std::string why =
        "every proposal was rejected (off the table, colliding or failed before) in " +
        std::to_string(config_.resample_tries) + " tries of " + std::to_string(R) + " rollouts";
    d.node = -1;
    d.reason = why;
    if (config_.storage_fallback) {
      const auto t0 = Clock::now();
      const std::optional<std::pair<int, Vec3>> f =
          storage_fallback(per, *ctx.table, r, failed_before);
      tm.collision += since(t0);
      if (f) {
        d.node = f->first;
        d.delta = f->second;
        d.fallback = true;
        d.reason = why + "; storage fallback";
        d.placement_points = (per.graph.nodes.block<1, 3>(d.node, 0) + d.delta.transpose());
        d.placement_cost = RowVec::Zero(1);
      }
    }
    return finish();
  }
  d.node = first.node;
  d.delta = first.deltas.row(first.pick).transpose();
  d.goal_score = goal_net && !first.storage ? first.scores(first.pick) : -1.0;
  d.to_goal = goal_net && d.goal_score > 0.5;
  d.fallback = first.storage;
  if (first.storage)
    d.reason =
        "rollout storage: the winning rollout stored this node where every proposal of "
        "its first step was rejected";
  d.rollout_error = chosen.error;
  d.rollout_steps = static_cast<int>(chosen.steps.size());

  // Lines 34-38: placement points near p_best among every accepted placement, and their cost.
  const Vec3 p_now = per.graph.nodes.block<1, 3>(first.node, 0).transpose();
  Mat all(static_cast<Index>(accepted.size()), 3);
  for (std::size_t m = 0; m < accepted.size(); ++m)
    all.row(static_cast<Index>(m)) =
        (p_now + first.deltas.row(accepted[m]).transpose()).transpose();
  const PlacementMap map =
      placement_map(p_now + d.delta, all, config_.placement_k, config_.placement_radius);
  d.placement_points = map.points;
  d.placement_cost = map.cost;
  return finish();
}

}  // namespace nerp::plan
