#include "train/collision_train_config.h"

#include "train/train_config_common.h"

namespace nerp::train {

nn::CollisionNetConfig collision_net_config(const Config& cfg, int* num_points) {
  nn::CollisionNetConfig c;
  const Config m = cfg.section("model");
  c.max_neighbours = m.get_int("max_neighbours", c.max_neighbours, 1, 4096);
  c.sa1_ratio = m.get_double("sa1_ratio", c.sa1_ratio, 1e-6, 1.0);
  c.sa1_radius = m.get_double("sa1_radius", c.sa1_radius, 1e-6, 10.0);
  c.sa1_hidden = m.get_int_list("sa1_hidden", c.sa1_hidden, 1, 8192);
  c.sa2_ratio = m.get_double("sa2_ratio", c.sa2_ratio, 1e-6, 1.0);
  c.sa2_radius = m.get_double("sa2_radius", c.sa2_radius, 1e-6, 10.0);
  c.sa2_hidden = m.get_int_list("sa2_hidden", c.sa2_hidden, 1, 8192);
  c.global_hidden = m.get_int_list("global_hidden", c.global_hidden, 1, 8192);
  c.head_hidden = m.get_int_list("head_hidden", c.head_hidden, 1, 8192);
  for (const auto& [key, list] : {std::pair{"sa1_hidden", &c.sa1_hidden},
                                  {"sa2_hidden", &c.sa2_hidden},
                                  {"global_hidden", &c.global_hidden},
                                  {"head_hidden", &c.head_hidden}})
    NERP_CHECK(!list->empty(),
               where(cfg.file(), "model." + std::string(key)) + ": expected at least one layer");
  const int points = m.get_int("num_points", 128, 8, 65536);
  if (num_points) *num_points = points;
  return c;
}

CollisionTrainConfig CollisionTrainConfig::from(const Config& cfg) {
  CollisionTrainConfig c;
  c.model = collision_net_config(cfg, &c.num_points);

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
