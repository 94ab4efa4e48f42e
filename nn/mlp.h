#pragma once
// An MLP from a spec: Linear layers with ReLU between them, optional dropout after chosen hidden
// layers, and no activation after the last layer (heads output logits; the sigmoid is applied
// where a probability is needed, so losses can use the stable BCE-with-logits).
#include <memory>
#include <vector>

#include "nn/linear.h"

namespace nerp::nn {

struct MlpSpec {
  std::vector<int> sizes;           // {in, hidden..., out}, at least 2 entries
  std::vector<bool> dropout_after;  // per hidden layer (sizes.size() - 2 entries) or empty
  double dropout = 0.0;             // probability for the layers marked above
};

template <typename T>
class Mlp : public Module<T> {
 public:
  Mlp(const MlpSpec& spec, Rng& init_rng);
  // x (N, sizes.front()) -> (N, sizes.back()). Dropout is active when `stochastic` (training, or
  // the planner's proposals); its masks come from `rng`, as for x's rows within `share`.
  ag::Var<T> forward(const ag::Var<T>& x, bool stochastic, Rng& rng, ag::RowShare share = {}) const;
  ag::Var<T> forward(const ag::Var<T>& x) const;  // deterministic (no dropout)
  const MlpSpec& spec() const { return spec_; }

 private:
  MlpSpec spec_;
  std::vector<std::unique_ptr<Linear<T>>> layers_;
};

}  // namespace nerp::nn
