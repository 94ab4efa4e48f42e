#pragma once
// Adagrad with torch.optim.Adagrad's exact semantics (defaults are the paper's IV-F):
//   step_p += 1;  g = grad + weight_decay * p;  clr = lr / (1 + (step_p - 1) lr_decay)
//   sum += g²;    p -= clr * g / (sqrt(sum) + eps)          (eps outside the square root)
// Parameters without a gradient are skipped and their step does not advance, as in PyTorch.
// State is keyed by parameter *name* (not position or pointer), so a checkpoint loads into a
// freshly built model and a mismatch is reported by name.
#include <map>
#include <string>

#include "core/safetensors.h"
#include "nn/module.h"

namespace nerp::nn {

struct AdagradOptions {
  double lr = 0.01;
  double lr_decay = 0.0;
  double weight_decay = 0.0;
  double initial_accumulator_value = 0.0;
  double eps = 1e-10;
};

template <typename T>
class Adagrad {
 public:
  Adagrad(std::vector<NamedParameter<T>> params, AdagradOptions options = {});

  void step();
  void zero_grad();
  const AdagradOptions& options() const { return options_; }

  // Adds "<prefix><name>.sum" (param shape) and "<prefix><name>.step" (I64 scalar) tensors.
  void save_state(safetensors::File& file, const std::string& prefix = "optim.") const;
  // requires: every parameter's state is in `file` with the right shape. Throws nerp::Error
  // naming `source` and the first missing or mismatched tensor; on error nothing is changed.
  void load_state(const safetensors::File& file, const std::string& source,
                  const std::string& prefix = "optim.");

  std::int64_t step_count(const std::string& name) const;

 private:
  struct State {
    MatT<T> sum;
    std::int64_t step = 0;
  };
  AdagradOptions options_;
  std::vector<NamedParameter<T>> params_;
  std::map<std::string, State> state_;
};

}  // namespace nerp::nn
