#include "nn/kgnn_encoder.h"

namespace nerp::nn {

template <typename T>
KGnnConv<T>::KGnnConv(int in, int out, Rng& rng)
    : lin_self_(in, out, true, rng), lin_neigh_(in, out, false, rng) {
  this->register_module("lin_self", lin_self_);
  this->register_module("lin_neigh", lin_neigh_);
}

template <typename T>
ag::Var<T> KGnnConv<T>::forward(const ag::Var<T>& x, const ag::IndexLists& neighbours) const {
  // max_t (W2 x_t) = row max over a gather of W2 X: one GEMM for all sets, then a cheap max.
  return ag::relu(
      ag::add(lin_self_.forward(x), ag::segment_max(lin_neigh_.forward(x), neighbours)));
}

template <typename T>
ag::Var<T> KGnnConv<T>::forward_pooled(const ag::Var<T>& h, const ag::IndexLists& members,
                                       const ag::IndexLists& neighbours) const {
  const ag::Var<T> self_term = ag::pooled_linear(h, lin_self_.weight, lin_self_.bias, members);
  const ag::Var<T> neigh_term = ag::pooled_linear(h, lin_neigh_.weight, ag::Var<T>(), members);
  return ag::relu(ag::add(self_term, ag::segment_max(neigh_term, neighbours)));
}

template <typename T>
KGnnEncoder<T>::KGnnEncoder(int in_features, int hidden, Rng& rng)
    : hidden_(hidden),
      conv1_0_(in_features, hidden, rng),
      conv1_1_(hidden, hidden, rng),
      conv2_0_(hidden + 1, hidden, rng),
      conv2_1_(hidden, hidden, rng),
      conv3_0_(hidden + 1, hidden, rng),
      conv3_1_(hidden, hidden, rng),
      readout_(3 * hidden, hidden, true, rng) {
  this->register_module("conv1.0", conv1_0_);
  this->register_module("conv1.1", conv1_1_);
  this->register_module("conv2.0", conv2_0_);
  this->register_module("conv2.1", conv2_1_);
  this->register_module("conv3.0", conv3_0_);
  this->register_module("conv3.1", conv3_1_);
  this->register_module("readout", readout_);
}

template <typename T>
ag::Var<T> KGnnEncoder<T>::level(const KSetLevel& sets, const ag::Var<T>& h1, const KGnnConv<T>& c0,
                                 const KGnnConv<T>& c1) const {
  if (sets.num_sets() == 0) return ag::Var<T>(MatT<T>::Zero(h1.rows(), hidden_));
  // Input [mean of members' h1, 1] (one iso type on a complete graph), folded into the first
  // convolution's GEMM over nodes (see pooled_linear).
  ag::Var<T> h = c1.forward(c0.forward_pooled(h1, sets.members, sets.neighbours), sets.neighbours);
  return ag::segment_max(h, sets.of_node);
}

template <typename T>
ag::Var<T> KGnnEncoder<T>::forward(const GraphBatch& batch, const ag::Var<T>& x) const {
  NERP_CHECK_SHAPE(x.rows() == batch.num_nodes(), "KGnnEncoder: features " + shape_str(x.value()) +
                                                      " but the batch has " +
                                                      std::to_string(batch.num_nodes()) + " nodes");
  ag::Var<T> h1 =
      conv1_1_.forward(conv1_0_.forward(x, batch.node_neighbours), batch.node_neighbours);
  ag::Var<T> m2 = level(batch.pairs, h1, conv2_0_, conv2_1_);
  ag::Var<T> m3 = level(batch.triples, h1, conv3_0_, conv3_1_);
  return readout_.forward(ag::concat_cols<T>({h1, m2, m3}));
}

template class KGnnConv<float>;
template class KGnnConv<double>;
template class KGnnEncoder<float>;
template class KGnnEncoder<double>;

}  // namespace nerp::nn
