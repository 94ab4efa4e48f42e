#include "nn/net_config.h"

#include <string>
#include <utility>

#include "core/error.h"

namespace nerp::nn {

NerpNetConfig read_nerp_net_config(const Config& m) {
  NerpNetConfig c;
  c.hidden = m.get_int("hidden", c.hidden, 1, 8192);
  c.selector_hidden = m.get_int_list("selector_hidden", c.selector_hidden, 1, 8192);
  c.delta_hidden = m.get_int_list("delta_hidden", c.delta_hidden, 1, 8192);
  c.goal_hidden = m.get_int_list("goal_hidden", c.goal_hidden, 1, 8192);
  c.delta_dropout = m.get_double("delta_dropout", c.delta_dropout, 0.0, 0.95);
  c.coordinate_scale = m.get_double("coordinate_scale", c.coordinate_scale, 0.0, 100.0);
  c.relative_delta = m.get_bool("relative_delta", c.relative_delta);
  c.occupancy_features = m.get_bool("occupancy_features", c.occupancy_features);
  c.size_features = m.get_bool("size_features", c.size_features);
  c.storage_delta_weight = m.get_double("storage_delta_weight", c.storage_delta_weight, 1e-3, 1e3);
  c.delta_best_of = m.get_int("delta_best_of", c.delta_best_of, 1, 64);
  NERP_CHECK(!c.delta_hidden.empty(),
             m.file() + ": model.delta_hidden: expected at least one hidden layer");
  return c;
}

CollisionNetConfig read_collision_net_config(const Config& m, int* num_points) {
  CollisionNetConfig c;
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
               where(m.file(), "model." + std::string(key)) + ": expected at least one layer");
  c.gap_feature = m.get_bool("gap_feature", c.gap_feature);
  c.in_features = c.gap_feature ? 2 : 1;
  const int points = m.get_int("num_points", 128, 8, 65536);
  if (num_points) *num_points = points;
  return c;
}

}  // namespace nerp::nn
