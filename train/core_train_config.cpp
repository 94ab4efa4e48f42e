#include "train/core_train_config.h"

#include "nn/net_config.h"
#include "train/train_config_common.h"

namespace nerp::train {

CoreTrainConfig CoreTrainConfig::from(const Config& cfg) {
  CoreTrainConfig c;
  c.model = nn::read_nerp_net_config(cfg.section("model"));

  c.optim = read_adagrad_options(cfg.section("optim"), c.optim);

  read_loop_settings(cfg.section("train"), c);

  const Config d = cfg.section("data");
  c.val_fraction = d.get_double("val_fraction", c.val_fraction, 0.0, 0.9);
  GoalNegativeOptions& gn = c.goal_negatives;
  gn.count = d.get_int("goal_negatives", gn.count, 0, 1000);
  gn.scale = d.get_double("goal_negative_scale", gn.scale, 1e-6, 10.0);
  gn.positive_radius = d.get_double("goal_positive_radius", gn.positive_radius, 0.0, 10.0);
  StorageTargetOptions& st = c.storage;
  const std::string target =
      d.get_string("storage_target", "expert", {"expert", "nearest_free", "widest_free"});
  st.target = target == "expert"         ? StorageTarget::kExpert
              : target == "nearest_free" ? StorageTarget::kNearestFree
                                         : StorageTarget::kWidestFree;
  st.gap = d.get_double("storage_gap", st.gap, 0.0, 1.0);
  st.edge_margin = d.get_double("storage_edge_margin", st.edge_margin, 0.0, 1.0);
  c.samples.alignment = parse_sample_alignment(
      d.get_string("alignment", "oracle", {"oracle", "features"}), "data.alignment");
  c.samples.node_position.kind =
      d.get_string("node_position", "centroid", {"centroid", "top"}) == "top"
          ? graph::NodePosition::Kind::kTop
          : graph::NodePosition::Kind::kCentroid;
  c.samples.node_position.top_band =
      d.get_double("top_band", c.samples.node_position.top_band, 0.0, 1.0);
  c.samples.features =
      graph::AlignmentParams::from_config(d.section("features"), c.samples.features);
  return c;
}

}  // namespace nerp::train
