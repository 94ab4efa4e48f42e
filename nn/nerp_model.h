#pragma once
// The NeRP core model (paper IV-A, IV-B, IV-E): encoder f_Θ, object selector h_Φ, δ-proposal
// π_Ω and goal satisfaction r_Ψ, trained jointly with eq. 9. Heads output logits; sigmoid()
// of them are the paper's scores.
#include <vector>

#include "core/free_region.h"
#include "nn/kgnn_encoder.h"
#include "nn/mlp.h"

namespace nerp::nn {

struct NerpNetConfig {
  int hidden = 512;  // k-GNN width and embedding size
  std::vector<int> selector_hidden{512, 256};
  std::vector<int> delta_hidden{512, 384, 256, 128};
  std::vector<int> goal_hidden{512, 256};
  double delta_dropout = 0.5;  // after the first three δ-proposal layers; 0 = the ablation
  // Not in the paper (0 and false are the paper's network; docs/design.md §networks):
  //  coordinate_scale s > 0: encode() sees every graph in scene-centred, scaled coordinates,
  //    V' = (V - c) / s with c the mean x, y of the graph's p_t and p_T (z is not shifted), so
  //    the inputs are O(1) and do not depend on where the scene sits on the table; δ-proposal
  //    outputs and goal-net δ inputs are in units of s as well.
  //  relative_delta: π_Ω predicts the move relative to the node's own offset d_i = p_T - p_t,
  //    δ = d_i + s π_Ω(z_i), and r_Ψ sees (δ - d_i) / s. A goal move is then a small residual
  //    (the partial-view bias) instead of a metre-scale output the MLP must reproduce to a
  //    millimetre; storage moves are a large residual. Eq. 9 is unchanged: the loss is still
  //    ||δ - δ̄|| on the returned δ.
  double coordinate_scale = 0;
  bool relative_delta = false;
  // Eq. 6's mean over graphs weights storage moves by this (1 = the paper's plain mean). With
  // relative_delta most samples (goal moves) are fit by a zero residual, and every sample's
  // ||δ - δ̄|| pulls with a unit gradient, so a heavier weight keeps the storage moves from
  // being given up for a head that outputs nothing (and whose dropout then varies nothing).
  double storage_delta_weight = 1.0;
  //  delta_best_of K > 1: in training, eq. 6 scores the nearest of K dropout draws of π_Ω
  //    (relaxed: the others keep kBestOfRelaxation of the weight) instead of one draw, so the
  //    draws learn to spread over what the partial views leave uncertain and Algorithm 1's B
  //    proposals cover the move, rather than scatter about one mean. 1 = eq. 6.
  int delta_best_of = 1;
  static constexpr double kBestOfRelaxation = 0.05;
  //  occupancy_features: the encoder also sees, per node i, how close its goal is to another
  //    object and how close it is to another object's goal (x, y, in units of s, capped at
  //    kOccupancyCap): o_i = min_{j != i} ||p_T,i - p_t,j||, b_i = min_{j != i} ||p_t,i - p_T,j||.
  //    Whether the goal of the moved object is occupied decides between a goal move and a
  //    storage move (the expert's rule), and a k-GNN reads it only as a learned comparison of
  //    every pair of nodes: without it the δ head proposed a tenth or more of the goal moves as
  //    if they were storage moves (p90 error 8.7 cm; README, "The networks, measured").
  bool occupancy_features = false;
  static constexpr double kOccupancyCap = 1.0;  // metres (more than any table's diagonal half)
  //  size_features: each node carries a seventh column, its footprint radius r_i as the current
  //    view shows it (graph::Segment::footprint_radius, in units of s). A storage spot is free
  //    when it is r_i + r_j from every other object j, and V holds positions only: without the
  //    radii the δ head cannot tell a free spot from one an object covers (its dropout-off
  //    storage proposal was clear in 61% of storage moves; README, "The networks, measured").
  bool size_features = false;

  double delta_unit() const { return coordinate_scale > 0 ? coordinate_scale : 1.0; }
  bool reads_nodes() const { return coordinate_scale > 0 || relative_delta; }
  // Columns of the node features x the model reads: V = [p_t, p_T], then r with size_features.
  int node_columns() const { return 6 + (size_features ? 1 : 0); }
  int encoder_features() const { return node_columns() + (occupancy_features ? 2 : 0); }
};

// Supervision for one batch: one expert step per graph.
template <typename T>
struct NerpTargets {
  std::vector<std::int32_t> selected;  // (G) local index of the moved object in each graph
  MatT<T> delta;                       // (G, 3) the expert's translation δ̄
  MatT<T> goal;                        // (G, 1) y_r: 1 for a goal move, 0 for a storage move
  // Optional extra goal-net rows (data.goal_negatives): row k asks r_Ψ about translation
  // extra_delta[k] of graph extra_graph[k]'s selected object, with label extra_goal[k]. Empty:
  // none (the paper's setup, and what evaluation uses).
  std::vector<std::int32_t> extra_graph;  // (M) graph of each extra row, in [0, G)
  MatT<T> extra_delta;                    // (M, 3) perturbed translations
  MatT<T> extra_goal;                     // (M, 1) 1 if the translation still reaches the goal
  // Optional (data.storage_target: nearest_free): one free region per graph, in the table
  // frame of the node features. A storage move's target is then the free spot nearest to
  // where its proposal lands, δ̄_g = nearest(p_t + δ̂_g) - p_t in x, y (z stays the label's):
  // eq. 6 measured to the set of spots the expert draws its storage label from, instead of to
  // one draw. Empty: the labels as given (the paper's).
  std::vector<FreeRegion> storage_free;  // (G) or empty
};

// A batch that is one process's share of a larger batch (data-parallel training,
// docs/design.md §16): its G graphs are graphs [graphs_before, graphs_before + G) of a batch of
// graphs_total. Each loss term is then the larger batch's mean restricted to these graphs (its
// sum over the share divided by the larger batch's count), so the shares' losses and gradients
// sum to the larger batch's, and dropout draws the larger batch's masks (ag::RowShare).
struct BatchShare {
  std::int32_t graphs_before = 0, graphs_total = 0;
  double delta_weight_total = 0;     // Σ_g w_g of eq. 6's weights over the larger batch
  std::int32_t goal_rows_total = 0;  // its G + M goal-net rows
};

// delta_best_of's score: K draws' errors, each (G, 1) -> (G, 1), per row (1 - ε) x the smallest
// + ε / (K - 1) x each other one (ε = NerpNetConfig::kBestOfRelaxation), so every draw keeps a
// little of the gradient and none is left untrained. One draw is returned as it is.
//   requires: K >= 1 draws of equal shape (G, 1).
template <typename T>
ag::Var<T> nearest_of(const std::vector<ag::Var<T>>& errors);

template <typename T>
struct NerpLoss {
  ag::Var<T> total;     // (1, 1) eq. 9: mean over graphs of the three terms
  ag::Var<T> selector;  // (1, 1) mean over graphs of the per-graph mean node BCE (eq. 3)
  ag::Var<T> delta;     // (1, 1) mean ||δ̂ - δ̄|| (eq. 6)
  ag::Var<T> goal;      // (1, 1) mean BCE (eq. 8) over the G rows and the M extra rows
  // The head outputs behind the losses, for metrics:
  ag::Var<T> selector_logits;  // (num_nodes, 1)
  ag::Var<T> delta_pred;       // (G, 3) δ̂ of the selected nodes (dropout as in the forward)
  ag::Var<T> goal_logits;      // (G, 1) r_Ψ(z_i, δ̄)
  MatT<T> delta_target;        // (G, 3) the δ̄ eq. 6 and r_Ψ were given (see storage_free)
};

template <typename T>
class NerpModel : public Module<T> {
 public:
  NerpModel(const NerpNetConfig& config, Rng& init_rng);

  // x (num_nodes, node_columns()) -> z (num_nodes, hidden)
  ag::Var<T> encode(const GraphBatch& batch, const ag::Var<T>& x) const;
  // z (N, hidden) -> selection logits (N, 1)
  ag::Var<T> selector_logits(const ag::Var<T>& z) const;
  // z_rows (B, hidden), v_rows (B, 6) the node features V_i = [p_t, p_T] of each row's node
  // (read only with relative_delta) -> δ (B, 3), metres. With `stochastic`, each row gets its
  // own dropout mask (training, and the planner's B replicas).
  // The dropout masks are those of rows in `share` (ag::RowShare).
  ag::Var<T> propose(const ag::Var<T>& z_rows, const MatT<T>& v_rows, bool stochastic, Rng& rng,
                     ag::RowShare share = {}) const;
  // z_rows (B, hidden), v_rows (B, 6) as propose, delta (B, 3) metres -> goal logits (B, 1)
  ag::Var<T> goal_logits(const ag::Var<T>& z_rows, const MatT<T>& v_rows,
                         const ag::Var<T>& delta) const;
  // x (num_nodes, node_columns()) -> the encoder's input (num_nodes, encoder_features()): x
  // itself, or scene-centred and scaled (coordinate_scale > 0), then the occupancy columns o, b
  // if asked.
  ag::Var<T> encoder_input(const GraphBatch& batch, const ag::Var<T>& x) const;

  // The joint objective (eq. 9) on a batch; dropout draws from `rng` when in train mode. With
  // `share`, the batch's part of the larger batch's objective (BatchShare).
  NerpLoss<T> loss(const GraphBatch& batch, const ag::Var<T>& x, const NerpTargets<T>& targets,
                   Rng& rng, const BatchShare* share = nullptr) const;

  const NerpNetConfig& config() const { return config_; }

 private:
  NerpNetConfig config_;
  KGnnEncoder<T> encoder_;
  Mlp<T> selector_, delta_, goal_;
};

}  // namespace nerp::nn
