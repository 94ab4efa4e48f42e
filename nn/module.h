#pragma once
// Module: named parameters and submodules, train/eval mode (PyTorch's nn.Module, minus magic).
// Modules own their parameters as members and register them by name in the constructor, so
// names are stable ("encoder.conv1.0.lin_self.weight") and checkpoints can be checked by name
// and shape. Modules are neither copyable nor movable: registration keeps member addresses.
#include <cstdint>
#include <string>
#include <vector>

#include "autograd/variable.h"

namespace nerp::nn {

template <typename T>
struct NamedParameter {
  std::string name;
  ag::Var<T>* var;
  std::vector<std::int64_t> shape;  // the PyTorch shape (a bias is {out}, stored here as (1, out))
};

template <typename T>
class Module {
 public:
  Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;
  virtual ~Module() = default;

  // All parameters, depth first in registration order, with dotted names.
  std::vector<NamedParameter<T>> named_parameters() const {
    std::vector<NamedParameter<T>> out;
    collect("", out);
    return out;
  }
  std::int64_t num_parameters() const {
    std::int64_t n = 0;
    for (const auto& p : named_parameters()) n += p.var->value().size();
    return n;
  }
  void zero_grad() {
    for (auto& p : named_parameters()) p.var->zero_grad();
  }
  // Train mode turns dropout on. Recursive.
  void train(bool on = true) {
    training_ = on;
    for (auto& [name, child] : children_) child->train(on);
  }
  void eval() { train(false); }
  bool is_training() const { return training_; }

 protected:
  void register_parameter(std::string name, ag::Var<T>& var, std::vector<std::int64_t> shape) {
    params_.push_back({std::move(name), &var, std::move(shape)});
  }
  void register_module(std::string name, Module& child) {
    children_.push_back({std::move(name), &child});
  }

 private:
  void collect(const std::string& prefix, std::vector<NamedParameter<T>>& out) const {
    for (const auto& p : params_) out.push_back({prefix + p.name, p.var, p.shape});
    for (const auto& [name, child] : children_) child->collect(prefix + name + ".", out);
  }

  std::vector<NamedParameter<T>> params_;
  std::vector<std::pair<std::string, Module*>> children_;
  bool training_ = true;
};

}  // namespace nerp::nn
