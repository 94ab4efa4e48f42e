#pragma once
// Settings of a collision-net training run (configs/train/collision.yaml), read from YAML with
// validation: every key has a type and a range, unknown keys are errors. The planner reads the
// same sections (model.*) from a run's config.yaml to rebuild the net it loads.
#include <cstdint>

#include "core/config.h"
#include "nn/adagrad.h"
#include "nn/collision_net.h"
#include "train/collision_pairs.h"

namespace nerp::train {

struct CollisionTrainConfig {
  nn::CollisionNetConfig model;
  int num_points = 128;  // model.num_points: points of the union the net sees (inference too)
  nn::AdagradOptions optim;
  std::uint64_t seed = 0;
  int batch = 32;  // pairs per step
  int epochs = 2;
  int threads = 0;  // 0 = all cores (pair generation and GEMMs)
  int log_every = 100;
  int val_every = 2000;         // steps; also at the end of every epoch
  int checkpoint_every = 1000;  // steps
  int keep_checkpoints = 3;
  bool augment_yaw = true;  // rotate each training pair about the table's z axis at random
  double threshold = 0.5;   // metrics.threshold: collides when sigmoid(logit) > threshold
  PairSamplingParams pairs;
  double val_fraction = 0.1;  // of the problems (split by problem)
  int max_val_pairs = 0;      // 0 = all validation pairs; else the first this many

  // Reads the sections model, optim, train, metrics, pairs, data of `cfg`. Throws nerp::Error
  // naming the file and key for wrong types and out-of-range values; the caller runs
  // cfg.check_unknown_keys().
  static CollisionTrainConfig from(const Config& cfg);
};

}  // namespace nerp::train
