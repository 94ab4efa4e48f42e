#pragma once
// The training loop of the NeRP core nets (eq. 9, Adagrad), with checkpoints and exact resume.
//
// Run folder layout (everything is written atomically; docs/design.md §12.2):
//   config.yaml        the resolved config of the run
//   curves.png         the curves of metrics.csv (PNG), redrawn at every validation
//   metrics.csv        step, epoch, train losses per head, validation metrics, lr, graphs/s
//   checkpoints/step-N.safetensors
//                      the newest `keep_checkpoints` (model, Adagrad, step, RNGs, data
//                      position, running loss sums)
//   best.safetensors   checkpoint at the lowest validation loss
//   model.safetensors  final weights for inference (PyTorch-loadable names)
//   run.json           seeds, versions, sizes, final metrics, status
// A resumed run (resume = true) continues from the newest checkpoint and produces the same
// parameters and metrics.csv losses as a run that was never stopped.
#include <string>
#include <vector>

#include "train/core_sample.h"
#include "train/core_train_config.h"
#include "train/metrics.h"
#include "train/run_folder.h"  // latest_checkpoint

namespace nerp::train {

struct CoreRunResult {
  std::int64_t steps = 0;    // optimiser steps done in total (including before a resume)
  bool interrupted = false;  // stopped by Ctrl-C after saving a checkpoint
  CoreMetrics val;           // validation metrics at the end (or at the interruption)
  double seconds = 0;        // wall time of this invocation
  double train_seconds = 0;  // wall time of the loop over all invocations of the run
};

// requires: `train` non-empty. Without resume, `run_dir` must not hold a run already (nothing is
// overwritten); with resume it must hold one with at least one checkpoint.
// ensures: the run folder above; throws nerp::Error naming the file and the problem otherwise.
CoreRunResult train_core(const CoreTrainConfig& cfg, const std::string& config_yaml,
                         const std::vector<CoreSample>& train, const std::vector<CoreSample>& val,
                         const std::string& run_dir, bool resume, bool show_progress = true);

}  // namespace nerp::train
