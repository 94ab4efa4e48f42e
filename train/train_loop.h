#pragma once
// The loop both trainers run (train/core_trainer.cpp, train/collision_trainer.cpp; docs/design.md
// §7): epochs over a per-epoch order of n items in batches; validation every val_every steps and
// at every epoch end; a metrics row every log_every steps and with every validation, over the
// running sums since the last row; a step checkpoint every checkpoint_every steps and at every
// epoch end; Ctrl-C (core/interrupt.h) saves a checkpoint and stops; the progress bar, whose
// quiet flag is restored afterwards; the loop's time summed over every invocation of a run.
// What a step, a validation, a row and a checkpoint are is the trainer's (LoopSteps).
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>

#include "core/progress.h"

namespace nerp::train {

// Where the loop is; with the trainer's own running sums, what a checkpoint stores.
struct LoopPosition {
  std::int64_t step = 0;  // optimiser steps done
  int epoch = 0;
  std::size_t pos = 0;  // items of this epoch's order already consumed
  double best_val = std::numeric_limits<double>::infinity();  // lowest validation loss
  std::int64_t sum_count = 0;  // steps in the running sums since the last metrics row
  double train_seconds = 0;    // loop time of the run's earlier invocations
};

// The cadence keys of a trainer's settings (train.{epochs, log_every, val_every,
// checkpoint_every}; train/train_config_common.h).
struct LoopCadence {
  int epochs = 1, log_every = 1, val_every = 1, checkpoint_every = 1;
  template <typename Settings>
  static LoopCadence of(const Settings& s) {
    return {s.epochs, s.log_every, s.val_every, s.checkpoint_every};
  }
};

struct LoopSteps {
  std::function<void(int epoch)> begin_epoch;  // the epoch's order (a function of seed and epoch)
  // One optimiser step on the items of the order from pos on; adds to the trainer's running
  // sums; returns how many items it used (>= 1).
  std::function<std::size_t()> train_step;
  std::function<void()> validate;  // may lower best_val (and save best.safetensors)
  // A metrics row (validated: with the last validation's columns), then the trainer's running
  // sums are reset (the loop resets sum_count).
  std::function<void(bool validated, double items_per_s)> write_row;
  std::function<void()> checkpoint;  // a step checkpoint of the current position
  // Whether to stop after this step (with its checkpoint); empty: on Ctrl-C (core/interrupt.h).
  // A data-parallel trainer agrees on it across ranks, which must stop at the same step.
  std::function<bool()> stop;
};

class TrainingLoop {
 public:
  // position: the run's (a resumed run's from its checkpoint); total_steps: of the whole run,
  // for the progress bar, which starts at position.step. The loop's clock starts here.
  TrainingLoop(LoopPosition& position, std::int64_t total_steps, bool show_progress);
  ~TrainingLoop();  // finish()

  // Runs until cadence.epochs epochs are done or Ctrl-C; true when interrupted (after the
  // checkpoint). requires: n >= 1.
  bool run(const LoopCadence& cadence, std::size_t n, const LoopSteps& steps);
  void finish();  // the bar finished, the quiet flag as it was; idempotent

  ProgressBar& bar() { return bar_; }
  double train_seconds() const;  // earlier invocations' plus this one's, so far

 private:
  using Clock = std::chrono::steady_clock;
  LoopPosition& p_;
  ProgressBar bar_;
  bool was_quiet_;
  bool quiet_changed_;
  bool finished_ = false;
  Clock::time_point start_;
};

}  // namespace nerp::train
