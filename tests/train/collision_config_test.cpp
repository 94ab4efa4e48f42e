// configs/train/collision.yaml parses with no unknown keys and is the paper's net; typos and bad
// values are named with their file and key.
#include <gtest/gtest.h>

#include "train/collision_train_config.h"

namespace nerp {
namespace {

const std::string kConfigs = std::string(NERP_SOURCE_DIR) + "/configs/train/";

TEST(CollisionConfig, ShippedFileIsThePaperNet) {
  Config cfg = Config::load(kConfigs + "collision.yaml");
  EXPECT_EQ(cfg.get_string("task", ""), "collision");
  const auto c = train::CollisionTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  const nn::CollisionNetConfig paper;
  EXPECT_EQ(c.model.sa1_hidden, paper.sa1_hidden);
  EXPECT_EQ(c.model.sa2_hidden, paper.sa2_hidden);
  EXPECT_EQ(c.model.global_hidden, paper.global_hidden);
  EXPECT_EQ(c.model.head_hidden, paper.head_hidden);
  EXPECT_EQ(c.model.sa1_radius, 0.4);
  EXPECT_EQ(c.model.sa2_radius, 0.6);
  EXPECT_EQ(c.optim.lr, 0.01);
  EXPECT_EQ(c.optim.eps, 1e-10);
  EXPECT_EQ(c.threshold, 0.5);
  EXPECT_NO_THROW(c.pairs.validate());
}

TEST(CollisionConfig, TyposAndBadValuesAreNamed) {
  auto message = [](const std::string& yaml, bool check_unknown) {
    try {
      Config cfg = Config::parse(yaml, "c.yaml");
      train::CollisionTrainConfig::from(cfg);
      if (check_unknown) cfg.check_unknown_keys();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("pairs:\n  pairs_per_problme: 3\n", true)
                .find("c.yaml: unknown key "
                      "'pairs.pairs_per_problme'"),
            std::string::npos);
  EXPECT_NE(message("model:\n  num_points: many\n", false).find("c.yaml: model.num_points"),
            std::string::npos);
  EXPECT_NE(message("metrics:\n  threshold: 1.5\n", false).find("c.yaml: metrics.threshold"),
            std::string::npos);
  EXPECT_NE(message("pairs:\n  far_min: 0.1\n  far_max: 0.05\n", false).find("c.yaml: pairs.far"),
            std::string::npos);
  EXPECT_NE(message("model:\n  head_hidden: []\n", false).find("c.yaml: model.head_hidden"),
            std::string::npos);
}

}  // namespace
}  // namespace nerp
