#include "nn/mlp.h"

namespace nerp::nn {

template <typename T>
Mlp<T>::Mlp(const MlpSpec& spec, Rng& init_rng) : spec_(spec) {
  NERP_CHECK(spec.sizes.size() >= 2, "Mlp: need at least input and output sizes");
  const std::size_t hidden = spec.sizes.size() - 2;
  NERP_CHECK(spec.dropout_after.empty() || spec.dropout_after.size() == hidden,
             "Mlp: dropout_after has " + std::to_string(spec.dropout_after.size()) +
                 " entries, expected one per hidden layer (" + std::to_string(hidden) + ")");
  NERP_CHECK(spec.dropout >= 0 && spec.dropout < 1,
             "Mlp: dropout must be in [0, 1), got " + std::to_string(spec.dropout));
  if (spec_.dropout_after.empty()) spec_.dropout_after.assign(hidden, false);
  for (std::size_t i = 0; i + 1 < spec.sizes.size(); ++i) {
    layers_.push_back(
        std::make_unique<Linear<T>>(spec.sizes[i], spec.sizes[i + 1], true, init_rng));
    this->register_module("layers." + std::to_string(i), *layers_.back());
  }
}

template <typename T>
ag::Var<T> Mlp<T>::forward(const ag::Var<T>& x, bool stochastic, Rng& rng,
                           ag::RowShare share) const {
  ag::Var<T> h = x;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    h = layers_[i]->forward(h);
    if (i + 1 == layers_.size()) break;
    h = ag::relu(h);
    if (spec_.dropout_after[i]) h = ag::dropout(h, spec_.dropout, stochastic, rng, share);
  }
  return h;
}

template <typename T>
ag::Var<T> Mlp<T>::forward(const ag::Var<T>& x) const {
  Rng unused(0);
  return forward(x, false, unused);
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace nerp::nn
