#include "nn/adagrad.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace nerp::nn {

template <typename T>
Adagrad<T>::Adagrad(std::vector<NamedParameter<T>> params, AdagradOptions options)
    : options_(options), params_(std::move(params)) {
  NERP_CHECK(options.lr >= 0, "Adagrad: lr must be >= 0, got " + std::to_string(options.lr));
  NERP_CHECK(options.lr_decay >= 0, "Adagrad: lr_decay must be >= 0");
  NERP_CHECK(options.weight_decay >= 0, "Adagrad: weight_decay must be >= 0");
  NERP_CHECK(options.initial_accumulator_value >= 0,
             "Adagrad: initial_accumulator_value must be >= 0");
  NERP_CHECK(options.eps >= 0, "Adagrad: eps must be >= 0");
  for (const auto& p : params_) {
    NERP_CHECK(!state_.count(p.name), "Adagrad: duplicate parameter name '" + p.name + "'");
    State s;
    s.sum = MatT<T>::Constant(p.var->rows(), p.var->cols(),
                              static_cast<T>(options.initial_accumulator_value));
    state_.emplace(p.name, std::move(s));
  }
}

template <typename T>
void Adagrad<T>::step() {
  const T eps = static_cast<T>(options_.eps);
  const T wd = static_cast<T>(options_.weight_decay);
  for (auto& p : params_) {
    if (!p.var->has_grad()) continue;
    State& s = state_.at(p.name);
    s.step += 1;
    const T clr =
        static_cast<T>(options_.lr / (1.0 + static_cast<double>(s.step - 1) * options_.lr_decay));
    T* value = p.var->mutable_value().data();
    T* sum = s.sum.data();
    const T* grad = p.var->grad().data();
    const Index n = s.sum.size();
    // One fused, vectorised pass per parameter (memory-bound: 4.8 M parameters at the paper's
    // sizes), in chunks split over the cores for the large matrices.
    constexpr Index kChunk = 1 << 14;
    const Index chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) if (chunks > 4)
    for (Index c = 0; c < chunks; ++c) {
      const Index begin = c * kChunk, len = std::min(kChunk, n - begin);
      using Arr = Eigen::Array<T, Eigen::Dynamic, 1>;
      Eigen::Map<Arr> v(value + begin, len), acc(sum + begin, len);
      const Eigen::Map<const Arr> g0(grad + begin, len);
      if (wd != T(0)) {
        const Arr g = g0 + wd * v;
        acc += g.square();
        v -= clr * g / (acc.sqrt() + eps);
      } else {
        acc += g0.square();
        v -= clr * g0 / (acc.sqrt() + eps);
      }
    }
  }
}

template <typename T>
void Adagrad<T>::zero_grad() {
  for (auto& p : params_) p.var->zero_grad();
}

template <typename T>
std::int64_t Adagrad<T>::step_count(const std::string& name) const {
  auto it = state_.find(name);
  NERP_CHECK(it != state_.end(), "Adagrad: no parameter named '" + name + "'");
  return it->second.step;
}

template <typename T>
void Adagrad<T>::save_state(safetensors::File& file, const std::string& prefix) const {
  for (const auto& p : params_) {
    const State& s = state_.at(p.name);
    file.tensors[prefix + p.name + ".sum"] = safetensors::from_matrix<T>(
        s.sum, p.shape, sizeof(T) == 8 ? safetensors::DType::F64 : safetensors::DType::F32);
    safetensors::Tensor step;
    step.dtype = safetensors::DType::I64;
    step.shape = {};
    step.data.resize(8);
    std::memcpy(step.data.data(), &s.step, 8);  // little-endian host (x86-64, aarch64)
    file.tensors[prefix + p.name + ".step"] = std::move(step);
  }
}

template <typename T>
void Adagrad<T>::load_state(const safetensors::File& file, const std::string& source,
                            const std::string& prefix) {
  std::map<std::string, State> loaded;
  for (const auto& p : params_) {
    const std::string sum_name = prefix + p.name + ".sum", step_name = prefix + p.name + ".step";
    auto sum = file.tensors.find(sum_name);
    auto step = file.tensors.find(step_name);
    NERP_CHECK(sum != file.tensors.end() && step != file.tensors.end(),
               source + ": optimiser state for parameter '" + p.name + "' is missing (expected '" +
                   sum_name + "' and '" + step_name + "')");
    NERP_CHECK(sum->second.shape == p.shape, source + ": optimiser state '" + sum_name +
                                                 "' has a different shape than the " +
                                                 "parameter (architecture mismatch?)");
    NERP_CHECK(step->second.dtype == safetensors::DType::I64 && step->second.data.size() == 8,
               source + ": '" + step_name + "' must be one I64");
    State s;
    s.sum = safetensors::to_matrix<T>(sum->second, p.var->rows(), p.var->cols(), sum_name);
    std::memcpy(&s.step, step->second.data.data(), 8);
    loaded.emplace(p.name, std::move(s));
  }
  state_ = std::move(loaded);
}

template class Adagrad<float>;
template class Adagrad<double>;

}  // namespace nerp::nn
