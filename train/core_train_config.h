#pragma once
// Settings of a core-model training run, read from YAML (configs/train/nerp.yaml) with
// validation: every key has a type and a range, unknown keys are errors.
#include <cstdint>
#include <string>

#include "core/config.h"
#include "nn/adagrad.h"
#include "nn/nerp_model.h"
#include "train/collate.h"
#include "train/dataset_samples.h"

namespace nerp::train {

struct CoreTrainConfig {
  nn::NerpNetConfig model;
  nn::AdagradOptions optim;
  std::uint64_t seed = 0;
  int batch = 64;
  int epochs = 30;
  int threads = 0;  // 0 = all cores
  int log_every = 50;
  int val_every = 500;         // steps; also at the end of every epoch
  int checkpoint_every = 500;  // steps
  int keep_checkpoints = 3;    // newest step checkpoints kept (best.safetensors is separate)
  double val_fraction = 0.1;   // of the problems (split by problem, not by step)
  // How samples are made from the dataset (data.alignment: oracle | features, data.features.*:
  // the feature alignment's settings, as the planner's perception.features.*).
  SampleOptions samples;
  // Extra goal-net rows per goal-move sample (data.goal_negatives, data.goal_negative_scale,
  // data.goal_positive_radius); drawn afresh at every step from Rng(seed).split("goal_negatives")
  // .split(step), so a resumed run draws the same ones.
  GoalNegativeOptions goal_negatives;
  // Storage moves' δ target (data.storage_target: expert | nearest_free | widest_free,
  // data.storage_gap, data.storage_edge_margin).
  StorageTargetOptions storage;

  // Reads the sections model, optim, train, data of `cfg`. Throws nerp::Error naming the file
  // and key for wrong types and out-of-range values; the caller runs cfg.check_unknown_keys().
  static CoreTrainConfig from(const Config& cfg);
};

}  // namespace nerp::train
