#pragma once
// The config sections both trainers read the same way (core nets and collision net): optim (the
// paper's Adagrad, IV-F) and the loop keys of train (seed, batch, epochs, threads, log/val/
// checkpoint cadence). One reader, so the two configs cannot drift apart.
#include <cstdint>
#include <limits>

#include "core/config.h"
#include "nn/adagrad.h"

namespace nerp::train {

// optim.{lr, lr_decay, weight_decay, initial_accumulator_value, eps}; absent keys keep `c`'s.
inline nn::AdagradOptions read_adagrad_options(const Config& optim, nn::AdagradOptions c) {
  const double inf = std::numeric_limits<double>::infinity();
  c.lr = optim.get_double("lr", c.lr, 0.0, inf);
  c.lr_decay = optim.get_double("lr_decay", c.lr_decay, 0.0, inf);
  c.weight_decay = optim.get_double("weight_decay", c.weight_decay, 0.0, inf);
  c.initial_accumulator_value =
      optim.get_double("initial_accumulator_value", c.initial_accumulator_value, 0.0, inf);
  c.eps = optim.get_double("eps", c.eps, 0.0, 1.0);
  return c;
}

// train.{seed, batch, epochs, threads, log_every, val_every, checkpoint_every,
// keep_checkpoints} into any settings struct with those members (CoreTrainConfig,
// CollisionTrainConfig); absent keys keep the struct's defaults.
template <typename Settings>
void read_loop_settings(const Config& t, Settings& c) {
  c.seed = static_cast<std::uint64_t>(t.get_int64("seed", 0, 0));
  c.batch = t.get_int("batch", c.batch, 1, 4096);
  c.epochs = t.get_int("epochs", c.epochs, 1, 100000);
  c.threads = t.get_int("threads", c.threads, 0, 256);
  c.log_every = t.get_int("log_every", c.log_every, 1);
  c.val_every = t.get_int("val_every", c.val_every, 1);
  c.checkpoint_every = t.get_int("checkpoint_every", c.checkpoint_every, 1);
  c.keep_checkpoints = t.get_int("keep_checkpoints", c.keep_checkpoints, 1, 1000);
}

}  // namespace nerp::train
