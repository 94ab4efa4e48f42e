#pragma once
// Module weights <-> safetensors, checked by name and shape in both directions.
#include <string>

#include "core/safetensors.h"
#include "nn/module.h"

namespace nerp::nn {

// Adds "<prefix><name>" for every parameter, in its PyTorch shape.
template <typename T>
void save_parameters(const Module<T>& module, safetensors::File& file,
                     const std::string& prefix = "",
                     safetensors::DType dtype = safetensors::DType::F32);

// requires: `file` holds exactly the module's parameters under `prefix` (other prefixes are
// ignored), each with the parameter's shape. Throws nerp::Error naming `source` and the first
// missing, unexpected or mismatched tensor; on error the module is unchanged.
template <typename T>
void load_parameters(Module<T>& module, const safetensors::File& file, const std::string& source,
                     const std::string& prefix = "");

// A standalone weights file (model.safetensors), loadable by PyTorch's safetensors.torch.
template <typename T>
void save_weights(const Module<T>& module, const std::string& path,
                  safetensors::DType dtype = safetensors::DType::F32);
template <typename T>
void load_weights(Module<T>& module, const std::string& path);

}  // namespace nerp::nn
