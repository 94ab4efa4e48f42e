// The shipped training configs parse, have no unknown keys and mean what their comments say.
#include <gtest/gtest.h>

#include "train/core_train_config.h"

namespace nerp {
namespace {

const std::string kConfigs = std::string(NERP_SOURCE_DIR) + "/configs/train/";

TEST(ConfigFiles, NerpYamlIsThePaperSetup) {
  Config cfg = Config::load(kConfigs + "nerp.yaml");
  const auto c = train::CoreTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  EXPECT_EQ(c.model.hidden, 512);
  EXPECT_EQ(c.model.delta_hidden, (std::vector<int>{512, 384, 256, 128}));
  EXPECT_EQ(c.model.delta_dropout, 0.5);
  EXPECT_EQ(c.optim.lr, 0.01);
  EXPECT_EQ(c.optim.eps, 1e-10);
}

TEST(ConfigFiles, NoDropoutAblationDiffersOnlyInDropout) {
  Config a = Config::load(kConfigs + "nerp.yaml");
  Config b = Config::load(kConfigs + "nerp-no-dropout.yaml");
  auto ca = train::CoreTrainConfig::from(a), cb = train::CoreTrainConfig::from(b);
  b.check_unknown_keys();
  EXPECT_EQ(cb.model.delta_dropout, 0.0);
  ca.model.delta_dropout = 0.0;
  EXPECT_EQ(ca.model.delta_hidden, cb.model.delta_hidden);
  EXPECT_EQ(ca.batch, cb.batch);
  EXPECT_EQ(ca.epochs, cb.epochs);
}

// nerp's recipe for the paper's planner and its w/o-dropout ablation (README "The networks").
TEST(ConfigFiles, OccupancyRecipeAndItsNoDropoutAblation) {
  Config a = Config::load(kConfigs + "nerp-occupancy.yaml");
  Config b = Config::load(kConfigs + "nerp-occupancy-no-dropout.yaml");
  auto ca = train::CoreTrainConfig::from(a), cb = train::CoreTrainConfig::from(b);
  a.check_unknown_keys();
  b.check_unknown_keys();
  EXPECT_TRUE(ca.model.occupancy_features && ca.model.relative_delta);
  EXPECT_EQ(ca.model.coordinate_scale, 0.25);
  EXPECT_EQ(ca.storage.target, train::StorageTarget::kNearestFree);
  EXPECT_EQ(ca.samples.node_position.kind, graph::NodePosition::Kind::kCentroid);
  EXPECT_EQ(ca.epochs, 6);
  EXPECT_EQ(ca.model.delta_dropout, 0.5);
  EXPECT_EQ(cb.model.delta_dropout, 0.0);
  cb.model.delta_dropout = 0.5;
  EXPECT_EQ(cb.model.occupancy_features, ca.model.occupancy_features);
  EXPECT_EQ(cb.storage.target, ca.storage.target);
  EXPECT_EQ(cb.epochs, ca.epochs);
  EXPECT_EQ(cb.goal_negatives.count, ca.goal_negatives.count);
}

TEST(ConfigFiles, TyposAndBadValuesAreNamed) {
  Config typo = Config::parse("train:\n  bacth: 64\n", "typo.yaml");
  train::CoreTrainConfig::from(typo);
  try {
    typo.check_unknown_keys();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("train.bacth"), std::string::npos) << e.what();
  }
  Config bad = Config::parse("train:\n  batch: 0\n", "bad.yaml");
  try {
    train::CoreTrainConfig::from(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: train.batch"), std::string::npos) << e.what();
  }
  Config draws = Config::parse("model:\n  delta_best_of: 0\n", "draws.yaml");
  try {
    train::CoreTrainConfig::from(draws);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("draws.yaml: model.delta_best_of"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(train::CoreTrainConfig::from(Config::parse("model:\n  delta_best_of: 4\n", "k.yaml"))
                .model.delta_best_of,
            4);
}

}  // namespace
}  // namespace nerp
