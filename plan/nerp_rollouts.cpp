#include "plan/nerp_rollouts.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "graph/scene_graph.h"

namespace nerp::plan::detail {

std::vector<double> node_errors(const Mat& nodes) {
  std::vector<double> e(static_cast<std::size_t>(nodes.rows()));
  for (Index i = 0; i < nodes.rows(); ++i)
    e[static_cast<std::size_t>(i)] = graph::planar_offset(nodes, i);
  return e;
}

double max_of(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

double sum_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

std::vector<int> nodes_not_at_goal(const std::vector<double>& errors, double tol) {
  std::vector<int> out;
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (errors[i] >= tol) out.push_back(static_cast<int>(i));
  return out;
}

int sample_node(const Mat* logits, Index row0, const std::vector<double>& errors, double tol,
                bool skip_at_goal, Rng& rng, const std::vector<char>* takeable) {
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
  const auto can_take = [&](int i) { return !takeable || (*takeable)[i] != 0; };
  for (int i = 0; i < n; ++i)
    if (!can_take(i)) w[i] = 0;
  double total = std::accumulate(w.begin(), w.end(), 0.0);
  if (!(total > 0)) {  // every score underflowed, or every node is at its goal
    for (int i = 0; i < n; ++i) w[i] = can_take(i) ? 1.0 : 0.0;
    total = std::accumulate(w.begin(), w.end(), 0.0);
    if (!(total > 0)) {  // nothing can be taken: the caller stops before this (kBeyondRobot)
      std::fill(w.begin(), w.end(), 1.0);
      total = n;
    }
  }
  double u = rng.uniform() * total;
  for (int i = 0; i < n; ++i) {
    if (u < w[i]) return i;
    u -= w[i];
  }
  return n - 1;
}

bool FailedMoves::refuses(int node, const Vec3& delta) const {
  return repeats_failed_move(moves_, observed_.block<1, 3>(node, 0).transpose(), delta, radius_);
}

std::optional<Vec3> storage_move(const CollisionChecker& checker, CollisionStats& stats,
                                 const Mat& observed, const Mat& nodes, const Mat& offsets, int i,
                                 const std::vector<int>& pending, const sim::TableSpec& table,
                                 const StorageSearch& search, Rng& rng,
                                 const std::function<bool(const Vec3&)>& reject) {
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
  return find_storage(observed, offsets, i, scenes, checker, table, search, rng, &stats, reject);
}

RolloutSearch::RolloutSearch(const PlannerConfig& config, const PlannerModel& model,
                             const CollisionChecker& checker, CollisionStats& stats,
                             const Perceived& per, const sim::TableSpec& table,
                             const FailedMoves& failed, const RobotMoves& robot, int horizon,
                             Rng& r, Rng& coll, DecisionTiming& timing)
    : config_(config),
      model_(model),
      checker_(checker),
      stats_(stats),
      per_(per),
      table_(table),
      failed_(failed),
      robot_(robot),
      horizon_(horizon),
      n_(per.num_nodes()),
      B_(config.num_proposals),
      r_(r),
      coll_(coll),
      tm_(timing),
      ro_(static_cast<std::size_t>(config.n_rollouts)) {
  // Line 8: every rollout starts from the observed graph, its clouds where they were seen.
  const double e0 = sum_of(node_errors(per.graph.nodes));
  for (Rollout& x : ro_) {
    x.nodes = per.graph.nodes;
    x.offsets = Mat::Zero(n_, 3);
    x.error = e0;
  }
  for (int i = 0; i < n_; ++i) takeable_.push_back(robot_.graspable(i) ? 1 : 0);
}

void RolloutSearch::run() {
  for (int s = 0; s < horizon_ && step(s); ++s) {
  }
}

bool RolloutSearch::step(int s) {
  const std::vector<int> active = active_rollouts();
  if (active.empty()) return false;
  const Encoded enc = encode(active, s);
  std::vector<Index> pending(active.size());  // indices into `active`
  std::iota(pending.begin(), pending.end(), 0);
  for (int t = 0; t < config_.resample_tries && !pending.empty(); ++t)
    pending = try_moves(enc, active, pending, s);
  end_stuck(enc, active, pending, s);
  return true;
}

std::vector<int> RolloutSearch::active_rollouts() const {
  std::vector<int> active;
  for (std::size_t k = 0; k < ro_.size(); ++k)
    if (!ro_[k].done) active.push_back(static_cast<int>(k));
  return active;
}

RolloutSearch::Encoded RolloutSearch::encode(const std::vector<int>& active, int s) {
  const Stamp t0 = stamp();
  const auto A = static_cast<Index>(active.size());
  const bool selector = config_.selector == SelectorMode::kModel;
  Encoded enc;
  if (s == 0) {  // every rollout is still the observed graph
    const Mat z0 = model_.encode(per_.graph.nodes, 1, per_.graph.radius);
    enc.z = z0.replicate(A, 1);
    if (selector) enc.logits = model_.selector_logits(z0).replicate(A, 1);
  } else {
    Mat stacked(A * n_, 6);
    for (Index a = 0; a < A; ++a)
      stacked.middleRows(a * n_, n_) = ro_[static_cast<std::size_t>(active[a])].nodes;
    enc.z = model_.encode(stacked, static_cast<int>(A), per_.graph.radius);
    if (selector) enc.logits = model_.selector_logits(enc.z);
  }
  add_since(t0, tm_.encoder, tm_.encoder_gflop);
  return enc;
}

std::vector<Index> RolloutSearch::try_moves(const Encoded& enc, const std::vector<int>& active,
                                            const std::vector<Index>& pending, int s) {
  std::vector<Attempt> at = draw_nodes(enc, active, pending);
  const Rows rows = proposal_rows(enc, at, pending);
  Stamp t0 = stamp();
  Mat deltas = draw_proposals(rows);
  if (config_.goal_snap_radius > 0) snap_to_goal(at, deltas);
  add_since(t0, tm_.proposals, tm_.proposals_gflop);
  const Mat logits = goal_logits(rows, deltas);
  for (std::size_t k = 0; k < at.size(); ++k) {
    score(at[k], static_cast<Index>(k), deltas, logits);
    screen_table(at[k], s);
    rank(at[k]);
  }
  t0 = stamp();
  collision_rounds(at);
  add_since(t0, tm_.collision, tm_.collision_gflop);
  return apply_picks(at, pending, s);
}

std::vector<Attempt> RolloutSearch::draw_nodes(const Encoded& enc, const std::vector<int>& active,
                                               const std::vector<Index>& pending) {
  std::vector<Attempt> at(pending.size());
  for (std::size_t k = 0; k < pending.size(); ++k) {
    const Index a = pending[k];
    Attempt& x = at[k];
    x.rollout = active[static_cast<std::size_t>(a)];
    const std::vector<double> errors = node_errors(ro_[static_cast<std::size_t>(x.rollout)].nodes);
    // robot_aware: a node no grasp can take is never drawn.
    x.node = sample_node(enc.selector(), a * n_, errors, config_.stop_tolerance,
                         config_.skip_nodes_at_goal, r_, takeable());
  }
  return at;
}

RolloutSearch::Rows RolloutSearch::proposal_rows(const Encoded& enc, const std::vector<Attempt>& at,
                                                 const std::vector<Index>& pending) const {
  const auto P = static_cast<Index>(at.size());
  Rows rows{Mat(P * B_, enc.z.cols()), Mat(P * B_, 6)};
  for (Index k = 0; k < P; ++k) {
    const Attempt& x = at[static_cast<std::size_t>(k)];
    const Index a = pending[static_cast<std::size_t>(k)];
    rows.z.middleRows(k * B_, B_) = enc.z.row(a * n_ + x.node).replicate(B_, 1);
    rows.v.middleRows(k * B_, B_) =
        ro_[static_cast<std::size_t>(x.rollout)].nodes.row(x.node).replicate(B_, 1);
  }
  return rows;
}

Mat RolloutSearch::draw_proposals(const Rows& rows) {
  const bool stochastic = config_.proposals == ProposalMode::kStochastic;
  Mat deltas = model_.propose(rows.z, rows.v, stochastic, r_);
  // A predicted dz would only make the imagined cloud float or sink into the table.
  deltas.col(2).setZero();
  return deltas;
}

void RolloutSearch::snap_to_goal(const std::vector<Attempt>& at, Mat& deltas) const {
  for (std::size_t k = 0; k < at.size(); ++k) {
    const Attempt& x = at[k];
    const Mat& v = ro_[static_cast<std::size_t>(x.rollout)].nodes;
    RowVec to_target = v.block<1, 3>(x.node, 3) - v.block<1, 3>(x.node, 0);
    to_target(2) = 0;
    const auto row0 = static_cast<Index>(k) * B_;
    for (Index b = row0; b < row0 + B_; ++b)
      if ((deltas.row(b) - to_target).norm() <= config_.goal_snap_radius) deltas.row(b) = to_target;
  }
}

Mat RolloutSearch::goal_logits(const Rows& rows, const Mat& deltas) {
  if (config_.goal != GoalMode::kModel) return Mat();
  const Stamp t0 = stamp();
  Mat logits = model_.goal_logits(rows.z, rows.v, deltas);
  add_since(t0, tm_.goal, tm_.goal_gflop);
  return logits;
}

void RolloutSearch::score(Attempt& x, Index k, const Mat& deltas, const Mat& logits) const {
  x.deltas = deltas.middleRows(k * B_, B_);
  if (config_.goal != GoalMode::kModel) {
    x.logits = RowVec::Constant(B_, 0.0f);
    x.scores = RowVec::Constant(B_, -1.0f);
    return;
  }
  x.logits = RowVec(logits.middleRows(k * B_, B_).transpose());
  x.scores = RowVec(x.logits.unaryExpr([](float v) { return 1.0f / (1.0f + std::exp(-v)); }));
}

void RolloutSearch::screen_table(Attempt& x, int s) const {
  const Rollout& rr = ro_[static_cast<std::size_t>(x.rollout)];
  x.off_table.assign(static_cast<std::size_t>(B_), 0);
  x.infeasible.assign(static_cast<std::size_t>(B_), 0);
  x.collides.assign(static_cast<std::size_t>(B_), -1);
  const Vec3 from = rr.offsets.row(x.node).transpose();
  for (int b = 0; b < B_; ++b) {
    const Vec3 shift = from + x.deltas.row(b).transpose();
    const bool free =
        checker_.on_table(x.node, shift) && !(s == 0 && failed_.refuses(x.node, shift));
    const bool can = free && robot_.can(x.node, shift, rr.offsets);
    x.off_table[static_cast<std::size_t>(b)] = can ? 0 : 1;
    x.infeasible[static_cast<std::size_t>(b)] = free && !can ? 1 : 0;
    if (can) x.order.push_back(b);
  }
}

void RolloutSearch::rank(Attempt& x) {
  if (config_.goal == GoalMode::kModel)
    std::stable_sort(x.order.begin(), x.order.end(),
                     [&](int u, int v) { return x.logits(u) > x.logits(v); });
  else
    r_.shuffle(x.order);
}

void RolloutSearch::collision_rounds(std::vector<Attempt>& at) {
  for (;;) {
    std::vector<std::pair<std::size_t, int>> who;
    const std::vector<CollisionChecker::Query> queries = next_queries(at, who);
    if (queries.empty()) return;
    const std::vector<std::uint8_t> hit = checker_.collides(queries, coll_, &stats_);
    for (std::size_t q = 0; q < queries.size(); ++q)
      at[who[q].first].collides[static_cast<std::size_t>(who[q].second)] =
          static_cast<std::int8_t>(hit[q]);
    if (!take_first_free(at)) return;
  }
}

std::vector<CollisionChecker::Query> RolloutSearch::next_queries(
    std::vector<Attempt>& at, std::vector<std::pair<std::size_t, int>>& who) const {
  const bool all = config_.collision_check == CollisionCheck::kAll;
  const auto chunk = static_cast<std::size_t>(config_.collision_chunk);
  std::vector<CollisionChecker::Query> queries;
  for (std::size_t k = 0; k < at.size(); ++k) {
    Attempt& x = at[k];
    if (x.pick >= 0) continue;
    const Mat& offsets = ro_[static_cast<std::size_t>(x.rollout)].offsets;
    const std::size_t end = all ? x.order.size() : std::min(x.order.size(), x.cursor + chunk);
    for (; x.cursor < end; ++x.cursor) {
      const int b = x.order[x.cursor];
      queries.push_back(
          {x.node, Vec3(offsets.row(x.node).transpose() + x.deltas.row(b).transpose()), &offsets});
      who.emplace_back(k, b);
    }
  }
  return queries;
}

bool RolloutSearch::take_first_free(std::vector<Attempt>& at) {
  bool more = false;
  for (Attempt& x : at) {
    // The first free candidate in checking order is the best (or the random) choice.
    for (std::size_t c = 0; c < x.cursor && x.pick < 0; ++c)
      if (x.collides[static_cast<std::size_t>(x.order[c])] == 0) x.pick = x.order[c];
    more = more || (x.pick < 0 && x.cursor < x.order.size());
  }
  return more;
}

std::vector<Index> RolloutSearch::apply_picks(const std::vector<Attempt>& at,
                                              const std::vector<Index>& pending, int s) {
  std::vector<Index> still;
  for (std::size_t k = 0; k < at.size(); ++k) {
    const Attempt& x = at[k];
    Rollout& rr = ro_[static_cast<std::size_t>(x.rollout)];
    if (s == 0) rr.first = x;
    if (x.pick < 0) {
      still.push_back(pending[k]);
      continue;
    }
    apply_move(rr, x.node, x.deltas.row(x.pick).transpose(), x.scores(x.pick), s);
  }
  return still;
}

void RolloutSearch::apply_move(Rollout& rr, int node, const Vec3& delta, double score,
                               int s) const {
  rr.nodes.block<1, 3>(node, 0) += delta.transpose();
  rr.offsets.row(node) += delta.transpose();
  const std::vector<double> e = node_errors(rr.nodes);
  rr.error = sum_of(e);
  rr.steps.push_back({node, delta, score, rr.error});
  // Done when every node the robot can take is within the tolerance (robot_aware: the others
  // cannot be moved; without it every node counts).
  double worst = 0;
  for (int i = 0; i < n_; ++i)
    if (robot_.graspable(i)) worst = std::max(worst, e[static_cast<std::size_t>(i)]);
  rr.done = worst < config_.stop_tolerance || s + 1 == horizon_;
}

void RolloutSearch::end_stuck(const Encoded& enc, const std::vector<int>& active,
                              const std::vector<Index>& stuck, int s) {
  for (const Index a : stuck) {
    Rollout& rr = ro_[static_cast<std::size_t>(active[static_cast<std::size_t>(a)])];
    rr.done = true;
    if (config_.rollout_storage) store_node(enc, a, rr, s);
  }
}

void RolloutSearch::store_node(const Encoded& enc, Index a, Rollout& rr, int s) {
  const Stamp t0 = stamp();
  const double tol = config_.stop_tolerance;
  const std::vector<double> e0 = node_errors(rr.nodes);
  const int node = sample_node(enc.selector(), a * n_, e0, tol, true, r_, takeable());
  const std::optional<Vec3> found = storage_move(
      checker_, stats_, per_.graph.nodes, rr.nodes, rr.offsets, node, nodes_not_at_goal(e0, tol),
      table_, StorageSearch{config_.storage_candidates, 1}, r_, [&](const Vec3& delta) {
        const Vec3 to = rr.offsets.row(node).transpose() + delta;
        return (s == 0 && failed_.refuses(node, delta)) || !robot_.can(node, to, rr.offsets);
      });
  add_since(t0, tm_.collision, tm_.collision_gflop);
  if (!found) return;
  if (s == 0) {  // the executed step, if this rollout wins: one checked, free proposal
    Attempt& x = rr.first;
    x.node = node;
    x.deltas = found->transpose();
    x.scores = x.logits = RowVec::Constant(1, -1.0f);
    x.off_table.assign(1, 0);
    x.infeasible.assign(1, 0);
    x.collides.assign(1, 0);
    x.order.assign(1, 0);
    x.cursor = 1;
    x.pick = 0;
    x.storage = true;
  }
  apply_move(rr, node, *found, -1.0, s);
}

int RolloutSearch::best() const {
  const double tol = config_.stop_tolerance;
  auto solved = [&](const Rollout& x) { return max_of(node_errors(x.nodes)) < tol; };
  auto better = [&](const Rollout& x, const Rollout& y) {
    const bool sx = solved(x), sy = solved(y);
    if (sx != sy) return sx;
    if (sx || x.error == y.error) return x.steps.size() < y.steps.size();
    return x.error < y.error;
  };
  int best = -1;
  for (std::size_t k = 0; k < ro_.size(); ++k) {
    if (ro_[k].steps.empty()) continue;
    if (best < 0 || better(ro_[k], ro_[static_cast<std::size_t>(best)])) best = static_cast<int>(k);
  }
  return best;
}

}  // namespace nerp::plan::detail
