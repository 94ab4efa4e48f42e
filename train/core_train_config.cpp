#include "train/core_train_config.h"

#include <limits>

namespace nerp::train {

CoreTrainConfig CoreTrainConfig::from(const Config& cfg) {
  CoreTrainConfig c;
  const Config m = cfg.section("model");
  c.model.hidden = m.get_int("hidden", c.model.hidden, 1, 8192);
  c.model.selector_hidden = m.get_int_list("selector_hidden", c.model.selector_hidden, 1, 8192);
  c.model.delta_hidden = m.get_int_list("delta_hidden", c.model.delta_hidden, 1, 8192);
  c.model.goal_hidden = m.get_int_list("goal_hidden", c.model.goal_hidden, 1, 8192);
  c.model.delta_dropout = m.get_double("delta_dropout", c.model.delta_dropout, 0.0, 0.95);
  NERP_CHECK(!c.model.delta_hidden.empty(),
             cfg.file() + ": model.delta_hidden: expected at least one hidden layer");

  const Config o = cfg.section("optim");
  const double inf = std::numeric_limits<double>::infinity();
  c.optim.lr = o.get_double("lr", c.optim.lr, 0.0, inf);
  c.optim.lr_decay = o.get_double("lr_decay", c.optim.lr_decay, 0.0, inf);
  c.optim.weight_decay = o.get_double("weight_decay", c.optim.weight_decay, 0.0, inf);
  c.optim.initial_accumulator_value =
      o.get_double("initial_accumulator_value", c.optim.initial_accumulator_value, 0.0, inf);
  c.optim.eps = o.get_double("eps", c.optim.eps, 0.0, 1.0);

  const Config t = cfg.section("train");
  c.seed = static_cast<std::uint64_t>(t.get_int64("seed", 0, 0));
  c.batch = t.get_int("batch", c.batch, 1, 4096);
  c.epochs = t.get_int("epochs", c.epochs, 1, 100000);
  c.threads = t.get_int("threads", c.threads, 0, 256);
  c.log_every = t.get_int("log_every", c.log_every, 1);
  c.val_every = t.get_int("val_every", c.val_every, 1);
  c.checkpoint_every = t.get_int("checkpoint_every", c.checkpoint_every, 1);
  c.keep_checkpoints = t.get_int("keep_checkpoints", c.keep_checkpoints, 1, 1000);

  const Config d = cfg.section("data");
  c.val_fraction = d.get_double("val_fraction", c.val_fraction, 0.0, 0.9);
  GoalNegativeOptions& gn = c.goal_negatives;
  gn.count = d.get_int("goal_negatives", gn.count, 0, 1000);
  gn.scale = d.get_double("goal_negative_scale", gn.scale, 1e-6, 10.0);
  gn.positive_radius = d.get_double("goal_positive_radius", gn.positive_radius, 0.0, 10.0);
  c.samples.alignment = parse_sample_alignment(
      d.get_string("alignment", "oracle", {"oracle", "features"}), "data.alignment");
  const Config f = d.section("features");
  graph::AlignmentParams& a = c.samples.features;
  a.max_cost = f.get_double("max_cost", a.max_cost, 1e-9, 1.0);
  a.descriptor.hue_bins = f.get_int("hue_bins", a.descriptor.hue_bins, 1, 360);
  a.descriptor.sat_bins = f.get_int("sat_bins", a.descriptor.sat_bins, 1, 360);
  a.descriptor.value_bins = f.get_int("value_bins", a.descriptor.value_bins, 1, 360);
  a.descriptor.weight_hue_sat = f.get_double("weight_hue_sat", a.descriptor.weight_hue_sat, 0.0);
  a.descriptor.weight_value = f.get_double("weight_value", a.descriptor.weight_value, 0.0);
  a.descriptor.weight_shape = f.get_double("weight_shape", a.descriptor.weight_shape, 0.0);
  try {
    a.validate();
  } catch (const Error& e) {
    throw Error(where(cfg.file(), "data.features") + ": " + e.what());
  }
  return c;
}

}  // namespace nerp::train
