#pragma once
// The training loop of the collision net u_ξ (BCE with logits, Adagrad), with checkpoints and
// exact resume. The run folder is the core trainer's (train/core_trainer.h) plus the pairs:
//   config.yaml, metrics.csv, curves.png, checkpoints/step-N.safetensors (newest few),
//   best.safetensors (lowest validation loss), model.safetensors (inference weights),
//   run.json (seeds, versions, sizes, pair statistics, final metrics, status),
//   pairs.safetensors (the pairs; see train/collision_pairs_file.h).
// A pair's input (subsample, rotation) is drawn from Rng(seed).split("input").split(epoch)
// .split(position in the epoch), so the data position alone restores the input stream: a
// resumed run gives the same parameters as one that was never stopped.
#include <string>

#include "train/collision_metrics.h"
#include "train/collision_pairs.h"
#include "train/collision_train_config.h"

namespace nerp::train {

struct CollisionRunResult {
  std::int64_t steps = 0;      // optimiser steps in total (including before a resume)
  bool interrupted = false;    // stopped by Ctrl-C after saving a checkpoint
  CollisionMetrics val;        // on the validation pairs at the end (or at the interruption)
  GapReference gap_reference;  // the same pairs judged by the observed gap alone (no net)
  double seconds = 0;          // wall time of this invocation
  double train_seconds = 0;    // wall time of the loop over all invocations of the run
};

// requires: data.train non-empty. Without resume, run_dir must not hold a run (nothing is
// overwritten); the pairs are written to run_dir/pairs.safetensors. With resume it must hold
// one with at least one checkpoint made with the same model.num_points.
// ensures: the run folder above; throws nerp::Error naming the file and the problem otherwise.
CollisionRunResult train_collision(const CollisionTrainConfig& cfg, const std::string& config_yaml,
                                   const CollisionData& data, const std::string& run_dir,
                                   bool resume, bool show_progress = true);

}  // namespace nerp::train
