#pragma once
// A training checkpoint: one safetensors file with the model ("model.*"), the optimiser state
// ("optim.*") and string metadata (step, RNG states, data position, config, versions), written
// atomically so an interrupted save never leaves a half file behind.
#include <map>
#include <string>

#include "nn/adagrad.h"

namespace nerp::nn {

inline constexpr const char* kCheckpointFormat = "nerp-checkpoint-1";

struct CheckpointMeta {
  std::int64_t step = 0;
  std::map<std::string, std::string> values;  // rng.*, data.*, config, anything the loop needs
};

template <typename T>
void save_checkpoint(const std::string& path, const Module<T>& model, const Adagrad<T>& optim,
                     const CheckpointMeta& meta);

// requires: a checkpoint of this format for this architecture. Throws nerp::Error naming the
// path and the problem (truncated, corrupt, other format, missing or mismatched tensor); the
// model and optimiser are left unchanged on error.
template <typename T>
CheckpointMeta load_checkpoint(const std::string& path, Module<T>& model, Adagrad<T>& optim);

}  // namespace nerp::nn
