#include "train/collate.h"

#include <cmath>

#include "core/error.h"

namespace nerp::train {

void StorageTargetOptions::validate() const {
  NERP_CHECK(std::isfinite(gap) && gap >= 0,
             "data.storage_gap: expected metres >= 0, got " + std::to_string(gap));
  NERP_CHECK(std::isfinite(edge_margin) && edge_margin >= 0,
             "data.storage_edge_margin: expected metres >= 0, got " + std::to_string(edge_margin));
}

FreeRegion storage_region(const CoreSample& s, const StorageTargetOptions& options) {
  const Index n = s.nodes.rows();
  NERP_CHECK(static_cast<Index>(s.radius.size()) == n,
             "storage_region: sample of problem " + std::to_string(s.problem) + " has " +
                 std::to_string(s.radius.size()) + " radii for " + std::to_string(n) + " nodes");
  const double r = s.radius[static_cast<std::size_t>(s.selected)];
  FreeRegion region;
  const Eigen::Vector2d half = s.table_half.cast<double>().array() - r - options.edge_margin;
  region.hi = half.cwiseMax(0.0);
  region.lo = -region.hi;
  for (Index j = 0; j < n; ++j) {
    if (j == s.selected) continue;
    const double clear = r + s.radius[static_cast<std::size_t>(j)] + options.gap;
    region.keep_out.push_back({{s.nodes(j, 0), s.nodes(j, 1)}, clear});
    region.keep_out.push_back({{s.nodes(j, 3), s.nodes(j, 4)}, clear});
  }
  return region;
}

CoreBatch collate(const std::vector<const CoreSample*>& samples,
                  const StorageTargetOptions& options) {
  NERP_CHECK(!samples.empty(), "collate: no samples");
  CoreBatch b;
  Index rows = 0;
  for (const CoreSample* s : samples) {
    NERP_CHECK_SHAPE(s->nodes.cols() == 6 && s->nodes.rows() >= 1,
                     "collate: sample of problem " + std::to_string(s->problem) + " has nodes " +
                         shape_str(s->nodes) + ", expected (n >= 1, 6)");
    NERP_CHECK(s->selected >= 0 && s->selected < s->nodes.rows(),
               "collate: sample of problem " + std::to_string(s->problem) + " selects node " +
                   std::to_string(s->selected) + " of " + std::to_string(s->nodes.rows()));
    b.graphs.append(static_cast<int>(s->nodes.rows()));
    rows += s->nodes.rows();
  }
  const Index g = static_cast<Index>(samples.size());
  b.x.resize(rows, 6);
  b.radius.resize(rows, 1);
  bool sized = true;
  b.targets.delta.resize(g, 3);
  b.targets.goal.resize(g, 1);
  for (Index i = 0; i < g; ++i) {
    const CoreSample& s = *samples[i];
    b.x.middleRows(b.graphs.node_offset[i], s.nodes.rows()) = s.nodes;
    sized = sized && static_cast<Index>(s.observed_radius.size()) == s.nodes.rows();
    for (Index j = 0; sized && j < s.nodes.rows(); ++j)
      b.radius(b.graphs.node_offset[i] + j, 0) = s.observed_radius[static_cast<std::size_t>(j)];
    b.targets.selected.push_back(s.selected);
    b.targets.delta.row(i) = s.delta.transpose();
    b.targets.goal(i, 0) = s.goal;
  }
  if (!sized) b.radius.resize(0, 1);
  if (options.target == StorageTarget::kNearestFree) {
    options.validate();
    for (const CoreSample* s : samples)
      b.targets.storage_free.push_back(storage_region(*s, options));
  }
  if (options.target == StorageTarget::kWidestFree) {
    options.validate();
    for (Index i = 0; i < g; ++i) {
      const CoreSample& s = *samples[i];
      if (s.goal > 0.5f) continue;
      const auto spot = storage_region(s, options).widest(kWidestStep);
      if (!spot) continue;  // no free spot at all: the expert's label stays
      const Eigen::Vector2d from(s.nodes(s.selected, 0), s.nodes(s.selected, 1));
      b.targets.delta.row(i).head(2) = (*spot - from).transpose().cast<float>();
    }
  }
  return b;
}

Mat model_input(const CoreBatch& batch, const nn::NerpNetConfig& config) {
  if (!config.size_features) return batch.x;
  NERP_CHECK(batch.radius.rows() == batch.x.rows(),
             "model.size_features: a sample of this batch has no observed footprint radii (a "
             "hand-made sample without them; data from a dataset has them)");
  Mat x(batch.x.rows(), 7);  // (num_nodes, 7) [V, r]
  x << batch.x, batch.radius;
  return x;
}

void GoalNegativeOptions::validate() const {
  NERP_CHECK(count >= 0 && count <= 1000,
             "data.goal_negatives: expected 0..1000, got " + std::to_string(count));
  NERP_CHECK(std::isfinite(scale) && scale > 0,
             "data.goal_negative_scale: expected metres > 0, got " + std::to_string(scale));
  NERP_CHECK(
      std::isfinite(positive_radius) && positive_radius >= 0,
      "data.goal_positive_radius: expected metres >= 0, got " + std::to_string(positive_radius));
}

void add_goal_negatives(CoreBatch& batch, const GoalNegativeOptions& options, Rng& rng,
                        Index goal_moves_before, Index goal_moves_after) {
  options.validate();
  const auto skip = [&](Index goal_moves) {
    for (Index k = 0; k < 2 * goal_moves * options.count; ++k) (void)rng.normal();
  };
  skip(goal_moves_before);
  auto& t = batch.targets;
  const Index g_count = t.goal.rows();
  Index goal_moves = 0;
  for (Index g = 0; g < g_count; ++g) goal_moves += t.goal(g, 0) > 0.5f ? 1 : 0;
  const Index m = goal_moves * options.count;
  t.extra_graph.clear();
  t.extra_graph.reserve(static_cast<std::size_t>(m));
  t.extra_delta.resize(m, 3);
  t.extra_goal.resize(m, 1);
  Index k = 0;
  const double r2 = options.positive_radius * options.positive_radius;
  for (Index g = 0; g < g_count; ++g) {
    if (!(t.goal(g, 0) > 0.5f)) continue;
    for (int n = 0; n < options.count; ++n, ++k) {
      const double ex = options.scale * rng.normal(), ey = options.scale * rng.normal();
      t.extra_graph.push_back(static_cast<std::int32_t>(g));
      t.extra_delta.row(k) = t.delta.row(g);
      t.extra_delta(k, 0) += static_cast<float>(ex);
      t.extra_delta(k, 1) += static_cast<float>(ey);
      t.extra_goal(k, 0) = ex * ex + ey * ey <= r2 ? 1.0f : 0.0f;
    }
  }
  skip(goal_moves_after);
}

}  // namespace nerp::train
