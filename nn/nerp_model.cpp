#include "nn/nerp_model.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace nerp::nn {
namespace {

MlpSpec head(int in, const std::vector<int>& hidden, int out) {
  MlpSpec s;
  s.sizes.push_back(in);
  s.sizes.insert(s.sizes.end(), hidden.begin(), hidden.end());
  s.sizes.push_back(out);
  return s;
}

MlpSpec delta_head(const NerpNetConfig& c) {
  MlpSpec s = head(c.hidden, c.delta_hidden, 3);
  // Dropout after every hidden layer but the last, as the paper's FC(256,128)-ReLU-FC(128,3).
  s.dropout_after.assign(c.delta_hidden.size(), false);
  for (std::size_t i = 0; i + 1 < c.delta_hidden.size(); ++i) s.dropout_after[i] = true;
  s.dropout = c.delta_dropout;
  return s;
}

}  // namespace

template <typename T>
NerpModel<T>::NerpModel(const NerpNetConfig& config, Rng& init_rng)
    : config_(config),
      encoder_(config.encoder_features(), config.hidden, init_rng),
      selector_(head(config.hidden, config.selector_hidden, 1), init_rng),
      delta_(delta_head(config), init_rng),
      goal_(head(config.hidden + 3, config.goal_hidden, 1), init_rng) {
  this->register_module("encoder", encoder_);
  this->register_module("selector", selector_);
  this->register_module("delta", delta_);
  this->register_module("goal", goal_);
}

namespace {

// v (n, 6) one graph's [p_t, p_T] -> (n, 2) the occupancy columns o, b (NerpNetConfig), metres.
template <typename T>
MatT<T> occupancy(const Eigen::Ref<const MatT<T>>& v) {
  const Index n = v.rows();
  MatT<T> out = MatT<T>::Constant(n, 2, static_cast<T>(NerpNetConfig::kOccupancyCap));
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      if (i == j) continue;
      const T goal_to_other = std::hypot(v(i, 3) - v(j, 0), v(i, 4) - v(j, 1));
      const T self_to_goal = std::hypot(v(i, 0) - v(j, 3), v(i, 1) - v(j, 4));
      out(i, 0) = std::min(out(i, 0), goal_to_other);
      out(i, 1) = std::min(out(i, 1), self_to_goal);
    }
  return out;
}

}  // namespace

template <typename T>
ag::Var<T> NerpModel<T>::encoder_input(const GraphBatch& batch, const ag::Var<T>& x) const {
  const int cols = config_.node_columns();
  NERP_CHECK_SHAPE(x.cols() == cols && x.rows() == batch.num_nodes(),
                   "encode: x " + shape_str(x.value()) + " is not (" +
                       std::to_string(batch.num_nodes()) + ", " + std::to_string(cols) + ")" +
                       (config_.size_features ? " (model.size_features: V and the radius)" : ""));
  if (!config_.reads_nodes() && !config_.occupancy_features) return x;
  MatT<T> v(x.rows(), config_.encoder_features());
  v.leftCols(cols) = x.value();
  const T inv = T(1) / static_cast<T>(config_.delta_unit());
  for (std::int32_t g = 0; g < batch.num_graphs(); ++g) {
    auto rows = v.middleRows(batch.node_offset[g], batch.graph_size(g));  // (n, cols [+ 2])
    if (config_.occupancy_features) rows.rightCols(2) = occupancy<T>(rows.leftCols(6));
    if (config_.coordinate_scale <= 0) continue;
    for (int axis = 0; axis < 2; ++axis) {  // x and y of p_t and p_T share one centre
      const T c = (rows.col(axis).sum() + rows.col(axis + 3).sum()) / T(2 * rows.rows());
      rows.col(axis).array() -= c;
      rows.col(axis + 3).array() -= c;
    }
    rows *= inv;  // positions, radii and occupancy distances alike: units of s
  }
  return ag::Var<T>(std::move(v));  // node features are data: no gradient flows into them
}

template <typename T>
ag::Var<T> NerpModel<T>::encode(const GraphBatch& batch, const ag::Var<T>& x) const {
  return encoder_.forward(batch, encoder_input(batch, x));
}

template <typename T>
ag::Var<T> NerpModel<T>::selector_logits(const ag::Var<T>& z) const {
  return selector_.forward(z);
}

namespace {

// v_rows (B, 6) -> d (B, 3) = p_T - p_t of each row's node.
template <typename T>
MatT<T> node_offsets(const MatT<T>& v_rows, Index rows, const char* what) {
  NERP_CHECK_SHAPE(v_rows.rows() == rows && v_rows.cols() == 6,
                   std::string(what) + ": v_rows " + shape_str(v_rows) + ", expected (" +
                       std::to_string(rows) + ", 6)");
  return v_rows.rightCols(3) - v_rows.leftCols(3);
}

// targets.delta with each storage move's x, y moved to the free spot nearest to where its
// proposal lands (NerpTargets::storage_free). pred (G, 3), v_sel (G, 6) -> (G, 3).
template <typename T>
MatT<T> storage_targets(const NerpTargets<T>& targets, const MatT<T>& pred, const MatT<T>& v_sel) {
  MatT<T> out = targets.delta;
  if (targets.storage_free.empty()) return out;
  NERP_CHECK_SHAPE(static_cast<Index>(targets.storage_free.size()) == out.rows(),
                   "NerpModel::loss: " + std::to_string(targets.storage_free.size()) +
                       " storage regions for " + std::to_string(out.rows()) + " graphs");
  for (Index g = 0; g < out.rows(); ++g) {
    if (targets.goal(g, 0) > T(0.5)) continue;
    const Eigen::Vector2d from = v_sel.row(g).head(2).transpose().template cast<double>();
    const Eigen::Vector2d lands = from + pred.row(g).head(2).transpose().template cast<double>();
    const auto spot = targets.storage_free[static_cast<std::size_t>(g)].nearest(lands);
    if (spot) out.row(g).head(2) = (*spot - from).transpose().template cast<T>();
  }
  return out;
}

}  // namespace

template <typename T>
ag::Var<T> nearest_of(const std::vector<ag::Var<T>>& errors) {
  const std::size_t k_count = errors.size();
  NERP_CHECK(k_count >= 1, "nearest_of: expected at least one draw");
  const Index g_count = errors[0].rows();
  for (const ag::Var<T>& e : errors)
    NERP_CHECK_SHAPE(e.rows() == g_count && e.cols() == 1,
                     "nearest_of: a draw's errors " + shape_str(e.value()) + ", expected (" +
                         std::to_string(g_count) + ", 1)");
  if (k_count == 1) return errors[0];
  std::vector<MatT<T>> w(k_count, MatT<T>(g_count, 1));
  const T rest =
      static_cast<T>(NerpNetConfig::kBestOfRelaxation / static_cast<double>(k_count - 1));
  for (Index g = 0; g < g_count; ++g) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < k_count; ++k)
      if (errors[k].value()(g, 0) < errors[best].value()(g, 0)) best = k;
    for (std::size_t k = 0; k < k_count; ++k)
      w[k](g, 0) = k == best ? static_cast<T>(1 - NerpNetConfig::kBestOfRelaxation) : rest;
  }
  ag::Var<T> sum = ag::mul(errors[0], ag::Var<T>(std::move(w[0])));
  for (std::size_t k = 1; k < k_count; ++k)
    sum = ag::add(sum, ag::mul(errors[k], ag::Var<T>(std::move(w[k]))));
  return sum;
}

template <typename T>
ag::Var<T> NerpModel<T>::propose(const ag::Var<T>& z_rows, const MatT<T>& v_rows, bool stochastic,
                                 Rng& rng, ag::RowShare share) const {
  ag::Var<T> out = delta_.forward(z_rows, stochastic, rng, share);  // (B, 3) in units of s
  const auto unit = static_cast<T>(config_.delta_unit());
  if (unit != T(1)) out = ag::scale(out, unit);
  if (!config_.relative_delta) return out;
  return ag::add(out, ag::Var<T>(node_offsets(v_rows, z_rows.rows(), "propose")));
}

template <typename T>
ag::Var<T> NerpModel<T>::goal_logits(const ag::Var<T>& z_rows, const MatT<T>& v_rows,
                                     const ag::Var<T>& delta) const {
  NERP_CHECK_SHAPE(delta.cols() == 3 && delta.rows() == z_rows.rows(),
                   "goal_logits: delta " + shape_str(delta.value()) + " does not match z " +
                       shape_str(z_rows.value()) + " (expected (B, 3))");
  if (!config_.reads_nodes()) return goal_.forward(ag::concat_cols<T>({z_rows, delta}));
  MatT<T> d = delta.value();  // δ is data here (the planner's proposals, the expert's label)
  if (config_.relative_delta) d -= node_offsets(v_rows, z_rows.rows(), "goal_logits");
  d /= static_cast<T>(config_.delta_unit());
  return goal_.forward(ag::concat_cols<T>({z_rows, ag::Var<T>(std::move(d))}));
}

template <typename T>
NerpLoss<T> NerpModel<T>::loss(const GraphBatch& batch, const ag::Var<T>& x,
                               const NerpTargets<T>& targets, Rng& rng,
                               const BatchShare* share) const {
  const std::int32_t g_count = batch.num_graphs();
  NERP_CHECK(g_count > 0, "NerpModel::loss: empty batch");
  NERP_CHECK(
      !share ||
          (share->graphs_before >= 0 && share->graphs_before + g_count <= share->graphs_total),
      "NerpModel::loss: a share of graphs [" + std::to_string(share ? share->graphs_before : 0) +
          ", +" + std::to_string(g_count) + ") in a batch of " +
          std::to_string(share ? share->graphs_total : 0));
  // The means' denominators: this batch's, or the larger batch's that it is a share of.
  const std::int32_t g_total = share ? share->graphs_total : g_count;
  NERP_CHECK_SHAPE(static_cast<std::int32_t>(targets.selected.size()) == g_count &&
                       targets.delta.rows() == g_count && targets.delta.cols() == 3 &&
                       targets.goal.rows() == g_count && targets.goal.cols() == 1,
                   "NerpModel::loss: targets for " + std::to_string(targets.selected.size()) +
                       " graphs, delta " + shape_str(targets.delta) + ", goal " +
                       shape_str(targets.goal) + " but the batch has " + std::to_string(g_count) +
                       " graphs");
  const std::int32_t n = batch.num_nodes();
  // Selector labels and weights: per-graph mean over nodes, then mean over graphs (eq. 3, 9).
  MatT<T> y = MatT<T>::Zero(n, 1), w(n, 1);
  std::vector<std::int32_t> rows(g_count);
  for (std::int32_t g = 0; g < g_count; ++g) {
    const std::int32_t size = batch.graph_size(g), sel = targets.selected[g];
    NERP_CHECK(sel >= 0 && sel < size, "NerpModel::loss: graph " + std::to_string(g) +
                                           " selects node " + std::to_string(sel) + " of " +
                                           std::to_string(size));
    rows[g] = batch.node_offset[g] + sel;
    y(rows[g], 0) = 1;
    w.middleRows(batch.node_offset[g], size).setConstant(T(1) / (T(size) * T(g_total)));
  }
  const ag::Var<T> z = encode(batch, x);
  NerpLoss<T> out;
  out.selector_logits = selector_logits(z);
  out.selector = ag::bce_with_logits(out.selector_logits, y, &w);
  const ag::Var<T> z_sel = ag::gather_rows(z, rows);  // (G, hidden): the mask operator M
  MatT<T> v_sel(g_count, 6);                          // (G, 6): V of the selected nodes
  for (std::int32_t g = 0; g < g_count; ++g) v_sel.row(g) = x.value().row(rows[g]).head(6);
  const bool stochastic = this->is_training();
  const ag::RowShare rows_share =
      share ? ag::RowShare{share->graphs_before, g_total - share->graphs_before - g_count}
            : ag::RowShare{};
  // Eq. 6 on one dropout draw, or (delta_best_of K > 1, training only) on the nearest of K.
  const int draws = stochastic ? config_.delta_best_of : 1;
  std::vector<ag::Var<T>> draw_errors;  // K x (G, 1)
  for (int k = 0; k < draws; ++k) {
    const ag::Var<T> pred = propose(z_sel, v_sel, stochastic, rng, rows_share);
    MatT<T> target = storage_targets(targets, pred.value(), v_sel);
    draw_errors.push_back(ag::row_l2_norm(ag::sub(pred, ag::Var<T>(target))));
    if (k == 0) {
      out.delta_pred = pred;
      out.delta_target = std::move(target);
    }
  }
  const ag::Var<T> delta_bar(out.delta_target);
  const ag::Var<T> errors = nearest_of(draw_errors);  // (G, 1)
  if (config_.storage_delta_weight == 1.0) {
    out.delta = share ? ag::scale(ag::sum(errors), T(1) / T(g_total)) : ag::mean(errors);
  } else {  // Σ_g w_g e_g / Σ_g w_g, w = 1 for goal moves, storage_delta_weight for storage
    MatT<T> w = MatT<T>::Ones(g_count, 1);
    for (std::int32_t g = 0; g < g_count; ++g)
      if (targets.goal(g, 0) < T(0.5)) w(g, 0) = static_cast<T>(config_.storage_delta_weight);
    w /= share ? static_cast<T>(share->delta_weight_total) : w.sum();
    out.delta = ag::sum(ag::mul(errors, ag::Var<T>(std::move(w))));
  }
  const auto m = static_cast<std::int32_t>(targets.extra_graph.size());
  if (m == 0) {
    out.goal_logits = goal_logits(z_sel, v_sel, delta_bar);
    out.goal = ag::bce_with_logits(out.goal_logits, targets.goal);
    if (share) out.goal = ag::scale(out.goal, T(g_count) / T(share->goal_rows_total));
  } else {
    NERP_CHECK_SHAPE(targets.extra_delta.rows() == m && targets.extra_delta.cols() == 3 &&
                         targets.extra_goal.rows() == m && targets.extra_goal.cols() == 1,
                     "NerpModel::loss: " + std::to_string(m) + " extra goal rows, delta " +
                         shape_str(targets.extra_delta) + ", goal " +
                         shape_str(targets.extra_goal) + " (expected (M, 3) and (M, 1))");
    // The extra rows reuse their graph's z_i: rows 0..G-1 are the expert's, then the extras.
    std::vector<std::int32_t> goal_rows(static_cast<std::size_t>(g_count + m));
    for (std::int32_t g = 0; g < g_count; ++g) goal_rows[g] = g;
    for (std::int32_t k = 0; k < m; ++k) {
      const std::int32_t g = targets.extra_graph[k];
      NERP_CHECK(g >= 0 && g < g_count, "NerpModel::loss: extra goal row " + std::to_string(k) +
                                            " names graph " + std::to_string(g) + " of " +
                                            std::to_string(g_count));
      goal_rows[g_count + k] = g;
    }
    MatT<T> deltas(g_count + m, 3), labels(g_count + m, 1);  // (G + M, 3), (G + M, 1)
    deltas << out.delta_target, targets.extra_delta;
    labels << targets.goal, targets.extra_goal;
    MatT<T> v_all(g_count + m, 6);  // (G + M, 6)
    for (std::int32_t k = 0; k < g_count + m; ++k) v_all.row(k) = v_sel.row(goal_rows[k]);
    const ag::Var<T> all =
        goal_logits(ag::gather_rows(z_sel, goal_rows), v_all, ag::Var<T>(deltas));
    goal_rows.resize(static_cast<std::size_t>(g_count));  // 0..G-1: the expert's rows
    out.goal_logits = ag::gather_rows(all, goal_rows);
    out.goal = ag::bce_with_logits(all, labels);
    if (share) out.goal = ag::scale(out.goal, T(g_count + m) / T(share->goal_rows_total));
  }
  out.total = ag::add(ag::add(out.selector, out.delta), out.goal);
  return out;
}

template class NerpModel<float>;
template class NerpModel<double>;
template ag::Var<float> nearest_of(const std::vector<ag::Var<float>>&);
template ag::Var<double> nearest_of(const std::vector<ag::Var<double>>&);

}  // namespace nerp::nn
