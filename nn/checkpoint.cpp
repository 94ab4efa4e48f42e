#include "nn/checkpoint.h"

#include "core/log.h"
#include "nn/state_dict.h"

namespace nerp::nn {

template <typename T>
void save_checkpoint(const std::string& path, const Module<T>& model, const Adagrad<T>& optim,
                     const CheckpointMeta& meta) {
  safetensors::File file;
  file.metadata = meta.values;
  file.metadata["format"] = kCheckpointFormat;
  file.metadata["step"] = std::to_string(meta.step);
  file.metadata["nerp_version"] = version_string();
  const auto dtype = sizeof(T) == 8 ? safetensors::DType::F64 : safetensors::DType::F32;
  save_parameters(model, file, "model.", dtype);
  optim.save_state(file, "optim.");
  safetensors::write(path, file);
}

template <typename T>
CheckpointMeta load_checkpoint(const std::string& path, Module<T>& model, Adagrad<T>& optim) {
  const safetensors::File file = safetensors::read(path);
  auto fmt = file.metadata.find("format");
  NERP_CHECK(fmt != file.metadata.end() && fmt->second == kCheckpointFormat,
             path + ": not a nerp checkpoint (metadata 'format' is " +
                 (fmt == file.metadata.end() ? std::string("missing") : "'" + fmt->second + "'") +
                 ", expected '" + kCheckpointFormat + "')");
  auto step = file.metadata.find("step");
  NERP_CHECK(step != file.metadata.end(), path + ": checkpoint metadata has no 'step'");
  CheckpointMeta meta;
  try {
    meta.step = std::stoll(step->second);
  } catch (const std::exception&) {
    throw Error(path + ": checkpoint 'step' is not an integer: '" + step->second + "'");
  }
  // Load the optimiser into a copy first: if either part is bad, neither is changed
  // (load_parameters itself validates every tensor before it writes any).
  Adagrad<T> staged = optim;
  staged.load_state(file, path, "optim.");
  load_parameters(model, file, path, "model.");
  optim = std::move(staged);
  meta.values = file.metadata;
  return meta;
}

template void save_checkpoint<float>(const std::string&, const Module<float>&,
                                     const Adagrad<float>&, const CheckpointMeta&);
template void save_checkpoint<double>(const std::string&, const Module<double>&,
                                      const Adagrad<double>&, const CheckpointMeta&);
template CheckpointMeta load_checkpoint<float>(const std::string&, Module<float>&, Adagrad<float>&);
template CheckpointMeta load_checkpoint<double>(const std::string&, Module<double>&,
                                                Adagrad<double>&);

}  // namespace nerp::nn
