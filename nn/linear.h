#pragma once
// Linear layer with PyTorch's nn.Linear layout and default initialisation:
// weight (out, in) and bias (out) ~ U(-1/sqrt(in), 1/sqrt(in)).
#include "autograd/ops.h"
#include "core/rng.h"
#include "nn/module.h"

namespace nerp::nn {

template <typename T>
class Linear : public Module<T> {
 public:
  Linear(int in, int out, bool bias, Rng& rng);
  // x (N, in) -> (N, out)
  ag::Var<T> forward(const ag::Var<T>& x) const { return ag::linear(x, weight, bias); }
  int in_features() const { return static_cast<int>(weight.cols()); }
  int out_features() const { return static_cast<int>(weight.rows()); }

  ag::Var<T> weight;  // (out, in)
  ag::Var<T> bias;    // (1, out), undefined without bias
};

}  // namespace nerp::nn
