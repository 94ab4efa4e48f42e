#pragma once
// Samples -> one batched forward pass: the graph batch, the node features and the targets.
#include <vector>

#include "core/free_region.h"
#include "core/rng.h"
#include "nn/nerp_model.h"
#include "train/core_sample.h"

namespace nerp::train {

struct CoreBatch {
  nn::GraphBatch graphs;
  Mat x;       // (num_nodes, 6) V
  Mat radius;  // (num_nodes, 1) CoreSample::observed_radius; (0, 1) when a sample had none
  nn::NerpTargets<float> targets;  // one expert step per graph
};

// The node features a model with `config` reads: x, or [x, radius] with model.size_features.
//   returns (num_nodes, config.node_columns()); throws nerp::Error when size_features is on
//   and a sample had no observed radii.
Mat model_input(const CoreBatch& batch, const nn::NerpNetConfig& config);

// Where eq. 6 puts a storage move's target (data.storage_target; docs/design.md §6.7). The
// expert draws its storage spot uniformly from the free spots, so the label is one random draw
// from a set, and the mean of ||δ - δ̄|| over draws is smallest near the middle of that set,
// which is usually on another object. kNearestFree scores a storage proposal by its distance to
// the set instead: the target is the free spot nearest to where the proposal lands, so any free
// spot costs nothing and a proposal is pulled out of the nearest footprint it overlaps.
// kWidestFree makes the label a function of the scene: the free spot farthest from every other
// footprint and the edge (FreeRegion::widest), so the mean that eq. 6 learns is itself free and
// a dropout proposal a few centimetres off it is still clear.
enum class StorageTarget { kExpert, kNearestFree, kWidestFree };

// Grid spacing of kWidestFree's search (metres; the spot is within step / sqrt(2) of the widest).
inline constexpr double kWidestStep = 0.01;

struct StorageTargetOptions {
  StorageTarget target = StorageTarget::kExpert;  // kExpert: the paper's label
  double gap = 0.01;          // metres kept from other footprints (the expert's storage_gap)
  double edge_margin = 0.01;  // metres kept from the table edge (the expert's edge_margin)

  void validate() const;  // throws nerp::Error naming the data.* key
};

// The free region of a storage move of sample s: centres of the selected object that keep its
// footprint on the table (edge_margin inside) and gap away from every other node's current and
// target footprint (observed positions, as the planner sees them). Table frame, metres.
//   requires: s.radius has one entry per node.
FreeRegion storage_region(const CoreSample& s, const StorageTargetOptions& options);

// requires: samples non-empty, each with nodes (n >= 1, 6) and selected in [0, n).
// With options.target == kNearestFree, targets.storage_free gets one region per graph (used
// for the storage moves only); with kWidestFree, each storage move's δ̄ (x, y) is moved to its
// region's widest spot (the label stays where the region is empty).
CoreBatch collate(const std::vector<const CoreSample*>& samples,
                  const StorageTargetOptions& options = {});

// Extra goal-net rows (docs/design.md §6.4): perturbed δ labelled by their distance to the
// target. Expert storage moves are the paper's only negatives, and they are far from
// the goal; perturbed goal moves teach r_Ψ how close to the target counts as reaching it, which
// is what the planner asks of it when it ranks dropout proposals.
struct GoalNegativeOptions {
  int count = 0;                  // rows per goal-move graph; 0 = off (the paper's setup)
  double scale = 0.03;            // metres: ε ~ N(0, scale²) in x and y (z unchanged)
  double positive_radius = 0.01;  // metres: label 1 when ||ε|| <= this, else 0

  void validate() const;  // throws nerp::Error naming the data.* key
};

// For every graph of `batch` whose target is a goal move: `count` rows δ̄ + ε with labels, in
// batch.targets.extra_* (graph order, then draw order). Draws only from `rng`. A batch that is a
// share of a larger one (data-parallel training) passes the goal moves of the larger batch
// before and after its graphs: their draws are made and dropped, so the share gets the rows the
// larger batch would have and `rng` ends where it would.
void add_goal_negatives(CoreBatch& batch, const GoalNegativeOptions& options, Rng& rng,
                        Index goal_moves_before = 0, Index goal_moves_after = 0);

}  // namespace nerp::train
