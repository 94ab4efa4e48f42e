#include "nn/state_dict.h"

#include <set>

#include "core/log.h"

namespace nerp::nn {
namespace {

std::string shape_text(const std::vector<std::int64_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

}  // namespace

template <typename T>
void save_parameters(const Module<T>& module, safetensors::File& file, const std::string& prefix,
                     safetensors::DType dtype) {
  for (const auto& p : module.named_parameters())
    file.tensors[prefix + p.name] = safetensors::from_matrix<T>(p.var->value(), p.shape, dtype);
}

template <typename T>
void load_parameters(Module<T>& module, const safetensors::File& file, const std::string& source,
                     const std::string& prefix) {
  const auto params = module.named_parameters();
  std::set<std::string> expected;
  std::vector<MatT<T>> values;
  for (const auto& p : params) {
    const std::string name = prefix + p.name;
    expected.insert(name);
    auto it = file.tensors.find(name);
    NERP_CHECK(it != file.tensors.end(), source + ": missing tensor '" + name + "'");
    NERP_CHECK(it->second.shape == p.shape, source + ": tensor '" + name + "' has shape " +
                                                shape_text(it->second.shape) +
                                                ", the model expects " + shape_text(p.shape));
    const safetensors::DType dt = it->second.dtype;
    NERP_CHECK(dt == safetensors::DType::F16 || dt == safetensors::DType::F32 ||
                   dt == safetensors::DType::F64,
               source + ": tensor '" + name + "' is " + safetensors::dtype_name(dt) +
                   "; weights are floating point (F16, F32 or F64)");
    values.push_back(safetensors::to_matrix<T>(it->second, p.var->rows(), p.var->cols(), name));
    // A diverged run's weights would plan garbage with exit 0; refuse them by name.
    NERP_CHECK(values.back().allFinite(),
               source + ": tensor '" + name + "' holds NaN or inf values (a diverged run?)");
  }
  for (const auto& [name, t] : file.tensors)
    if (name.rfind(prefix, 0) == 0 && !expected.count(name))
      throw Error(source + ": unexpected tensor '" + name + "' (not a parameter of this model)");
  for (std::size_t i = 0; i < params.size(); ++i)
    params[i].var->mutable_value() = std::move(values[i]);
}

template <typename T>
void save_weights(const Module<T>& module, const std::string& path, safetensors::DType dtype) {
  safetensors::File file;
  file.metadata["format"] = "nerp-weights-1";
  file.metadata["nerp_version"] = version_string();
  save_parameters(module, file, "", dtype);
  safetensors::write(path, file);
}

template <typename T>
void load_weights(Module<T>& module, const std::string& path) {
  load_parameters(module, safetensors::read(path), path, "");
}

#define NERP_INSTANTIATE(T)                                                                  \
  template void save_parameters<T>(const Module<T>&, safetensors::File&, const std::string&, \
                                   safetensors::DType);                                      \
  template void load_parameters<T>(Module<T>&, const safetensors::File&, const std::string&, \
                                   const std::string&);                                      \
  template void save_weights<T>(const Module<T>&, const std::string&, safetensors::DType);   \
  template void load_weights<T>(Module<T>&, const std::string&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::nn
