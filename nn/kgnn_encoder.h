#pragma once
// The 1-2-3-GNN encoder f_Θ (Morris et al., local k-GNNs with max aggregation;
// docs/design.md §6.2).
//
//   level 1: h1 = conv(conv(V))                                on the object graph
//   level 2: h2 = conv(conv([mean of members' h1, 1]))         on 2-sets (iso column constant
//   level 3: h3 = conv(conv([mean of members' h1, 1]))         on 3-sets  on a complete graph)
//   z_i   = Linear([h1_i, max_{S∋i} h2_S, max_{S∋i} h3_S])     node embeddings
// with conv(x)_s = ReLU(W1 x_s + b + max_{t∈N(s)} W2 x_t) (eq. 1). Levels a graph is too small
// for (no 2-sets at n = 1, no 3-sets at n <= 2) contribute zeros to its nodes' readout.
#include <memory>

#include "nn/graph_batch.h"
#include "nn/linear.h"

namespace nerp::nn {

// One k-GNN convolution (eq. 1).
template <typename T>
class KGnnConv : public Module<T> {
 public:
  KGnnConv(int in, int out, Rng& rng);
  // x (S, in), neighbours over the S rows -> (S, out)
  ag::Var<T> forward(const ag::Var<T>& x, const ag::IndexLists& neighbours) const;
  // The same on set inputs x_s = [mean_{i∈s} h_i, 1] without building them (pooled_linear):
  // h (N, in - 1), members and neighbours over the S sets -> (S, out)
  ag::Var<T> forward_pooled(const ag::Var<T>& h, const ag::IndexLists& members,
                            const ag::IndexLists& neighbours) const;

 private:
  Linear<T> lin_self_;   // W1, b
  Linear<T> lin_neigh_;  // W2 (no bias: a bias inside the max would just shift it)
};

template <typename T>
class KGnnEncoder : public Module<T> {
 public:
  KGnnEncoder(int in_features, int hidden, Rng& rng);
  // x (num_nodes, in_features) node features of the batch -> z (num_nodes, hidden)
  ag::Var<T> forward(const GraphBatch& batch, const ag::Var<T>& x) const;
  int hidden() const { return hidden_; }

 private:
  // A k-set level: pool level-1 outputs into sets, two convs, max back onto nodes.
  // h1 (num_nodes, hidden) -> (num_nodes, hidden)
  ag::Var<T> level(const KSetLevel& sets, const ag::Var<T>& h1, const KGnnConv<T>& c0,
                   const KGnnConv<T>& c1) const;

  int hidden_;
  KGnnConv<T> conv1_0_, conv1_1_, conv2_0_, conv2_1_, conv3_0_, conv3_1_;
  Linear<T> readout_;
};

}  // namespace nerp::nn
