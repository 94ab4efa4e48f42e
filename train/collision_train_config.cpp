#include "train/collision_train_config.h"

#include "nn/net_config.h"
#include "train/train_config_common.h"

namespace nerp::train {

CollisionTrainConfig CollisionTrainConfig::from(const Config& cfg) {
  CollisionTrainConfig c;
  c.model = nn::read_collision_net_config(cfg.section("model"), &c.num_points);

  c.optim = read_adagrad_options(cfg.section("optim"), c.optim);

  const Config t = cfg.section("train");
  read_loop_settings(t, c);
  c.augment_yaw = t.get_bool("augment_yaw", c.augment_yaw);

  c.threshold = cfg.section("metrics").get_double("threshold", c.threshold, 1e-6, 1 - 1e-6);

  const Config p = cfg.section("pairs");
  PairSamplingParams& s = c.pairs;
  s.pairs_per_problem = p.get_int("pairs_per_problem", s.pairs_per_problem, 1, 100000);
  s.views_per_problem = p.get_int("views_per_problem", s.views_per_problem, 1, 1000);
  s.pairs_per_contact = p.get_int("pairs_per_contact", s.pairs_per_contact, 1, 1000);
  s.near_fraction = p.get_double("near_fraction", s.near_fraction, 0.0, 1.0);
  s.far_fraction = p.get_double("far_fraction", s.far_fraction, 0.0, 1.0);
  s.near_scale = p.get_double("near_scale", s.near_scale, 1e-5, 0.1);
  s.near_max = p.get_double("near_max", s.near_max, 1e-5, 0.15);
  s.far_min = p.get_double("far_min", s.far_min, 1e-5, 0.15);
  s.far_max = p.get_double("far_max", s.far_max, 1e-5, 0.15);
  s.deep_min = p.get_double("deep_min", s.deep_min, 1e-5, 1.0);
  s.deep_max = p.get_double("deep_max", s.deep_max, 1e-5, 1.0);
  s.z_jitter = p.get_double("z_jitter", s.z_jitter, 0.0, 0.5);
  s.tolerance = p.get_double("tolerance", s.tolerance, 1e-6, 0.01);
  try {
    s.validate();
  } catch (const Error& e) {
    throw Error(cfg.file() + ": " + e.what());
  }

  const Config d = cfg.section("data");
  c.val_fraction = d.get_double("val_fraction", c.val_fraction, 0.0, 0.9);
  c.max_val_pairs = d.get_int("max_val_pairs", c.max_val_pairs, 0);
  return c;
}

}  // namespace nerp::train
