// Storage moves' δ target from the free region (data.storage_target: nearest_free |
// widest_free): the region a sample gives, the targets the loss uses, their gradient, and the
// config keys.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "core/config.h"
#include "core/error.h"
#include "nn/nn_test_util.h"
#include "train/collate.h"
#include "train/core_train_config.h"

namespace nerp {
namespace {

using ag::Var;

// Three objects on a 0.8 x 0.6 table; node 0 is moved. goal: a goal or a storage move.
train::CoreSample sample(bool goal) {
  train::CoreSample s;
  s.nodes.resize(3, 6);
  s.nodes << 0.00, 0.00, 0.02, 0.10, 0.00, 0.02,  //
      0.10, 0.00, 0.02, -0.20, 0.10, 0.02,        //
      -0.10, -0.10, 0.02, 0.00, 0.00, 0.02;
  s.selected = 0;
  s.delta = Vec3(0.25, 0.2, 0.0);
  s.goal = goal ? 1.0f : 0.0f;
  s.objects = {0, 1, 2};
  s.radius = {0.04f, 0.03f, 0.05f};
  s.table_half = {0.4f, 0.3f};
  return s;
}

TEST(StorageTarget, RegionKeepsTheEdgeAndEveryOtherFootprintAtAGap) {
  const train::CoreSample s = sample(false);
  const FreeRegion r = train::storage_region(s, {train::StorageTarget::kNearestFree, 0.01, 0.02});
  EXPECT_NEAR(r.hi.x(), 0.4 - 0.04 - 0.02, 1e-6);
  EXPECT_NEAR(r.lo.y(), -(0.3 - 0.04 - 0.02), 1e-6);
  ASSERT_EQ(r.keep_out.size(), 4u);  // nodes 1 and 2, current and target
  EXPECT_NEAR(r.keep_out[0].radius, 0.04 + 0.03 + 0.01, 1e-6);
  EXPECT_NEAR(r.keep_out[3].centre.x(), 0.0, 1e-9);  // node 2's target
  EXPECT_NEAR(r.keep_out[3].radius, 0.04 + 0.05 + 0.01, 1e-6);
  EXPECT_FALSE(r.contains({0.0, 0.0}));  // on node 2's target
  EXPECT_TRUE(r.contains({0.25, 0.2}));
}

TEST(StorageTarget, StorageRowsAreMovedToTheNearestFreeSpotAndGoalRowsKeepTheirLabel) {
  const train::CoreSample storage = sample(false), goal = sample(true);
  const train::StorageTargetOptions on{train::StorageTarget::kNearestFree, 0.01, 0.01};
  const train::CoreBatch b = train::collate({&storage, &goal}, on);
  ASSERT_EQ(b.targets.storage_free.size(), 2u);
  Rng init(3), unused(0);
  nn::NerpModel<float> model(test::small_config(), init);
  model.eval();
  const auto loss = model.loss(b.graphs, Var<float>(b.x), b.targets, unused);
  const Mat& pred = loss.delta_pred.value();
  // Storage: p_t + δ̄ is the region's nearest point to p_t + δ̂ (p_t of node 0 is the origin).
  const Eigen::Vector2d lands = pred.row(0).head(2).transpose().cast<double>();
  const Eigen::Vector2d spot = *b.targets.storage_free[0].nearest(lands);
  EXPECT_NEAR(loss.delta_target(0, 0), spot.x(), 1e-6);
  EXPECT_NEAR(loss.delta_target(0, 1), spot.y(), 1e-6);
  EXPECT_FLOAT_EQ(loss.delta_target(0, 2), 0.0f);  // z stays the label's
  EXPECT_TRUE(b.targets.storage_free[0].contains(spot));
  EXPECT_NE(loss.delta_target(0, 0), storage.delta.x());  // an untrained δ̂ is not the label
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(loss.delta_target(1, c), goal.delta[c]);
  const double expected = 0.5 * ((pred.row(0) - loss.delta_target.row(0)).norm() +
                                 (pred.row(1) - loss.delta_target.row(1)).norm());
  EXPECT_NEAR(loss.delta.item(), expected, 1e-6);

  const train::CoreBatch off = train::collate({&storage, &goal});
  EXPECT_TRUE(off.targets.storage_free.empty());
  const auto plain = model.loss(off.graphs, Var<float>(off.x), off.targets, unused);
  EXPECT_FLOAT_EQ(plain.delta_target(0, 0), storage.delta.x());
}

TEST(StorageTarget, WidestFreeMovesStorageLabelsToTheRegionsWidestSpotAndKeepsGoalLabels) {
  const train::CoreSample storage = sample(false), goal = sample(true);
  const train::StorageTargetOptions on{train::StorageTarget::kWidestFree, 0.01, 0.01};
  const train::CoreBatch b = train::collate({&storage, &goal}, on);
  EXPECT_TRUE(b.targets.storage_free.empty());  // a fixed label: the loss needs no region
  const FreeRegion r = train::storage_region(storage, on);
  const Eigen::Vector2d spot = *r.widest(train::kWidestStep);
  // p_t of node 0 is the origin, so δ̄ (x, y) is the spot; z stays the expert's.
  EXPECT_NEAR(b.targets.delta(0, 0), spot.x(), 1e-6);
  EXPECT_NEAR(b.targets.delta(0, 1), spot.y(), 1e-6);
  EXPECT_FLOAT_EQ(b.targets.delta(0, 2), storage.delta.z());
  EXPECT_TRUE(r.contains(spot));
  // Wider than the expert's own spot (0.25, 0.2), which is free but 2 cm from the edge.
  EXPECT_GT(r.clearance(spot), r.clearance({0.25, 0.2}) + 0.01);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(b.targets.delta(1, c), goal.delta[c]);
}

TEST(StorageTarget, DeltaLossMatchesFiniteDifferences) {
  // Double precision, dropout on. The target moves with δ̂, yet ||δ̂ - δ̄|| is the distance to
  // the free set, whose gradient is the unit vector from the nearest spot (envelope theorem):
  // treating δ̄ as data is exact for eq. 6. (r_Ψ is given δ̄ as data on purpose, as it is given
  // the label, so the total's gradient is not the derivative of the total through δ̄.)
  const train::CoreSample storage = sample(false), goal = sample(true);
  const train::CoreBatch fb =
      train::collate({&storage, &goal}, {train::StorageTarget::kNearestFree, 0.01, 0.01});
  nn::NerpTargets<double> t;
  t.selected = fb.targets.selected;
  t.delta = fb.targets.delta.cast<double>();
  t.goal = fb.targets.goal.cast<double>();
  t.storage_free = fb.targets.storage_free;
  Rng init(4);
  nn::NerpModel<double> model(test::small_config(), init);
  model.train();
  std::vector<Var<double>> inputs;
  for (const auto& p : model.named_parameters()) inputs.push_back(*p.var);
  auto f = [&](std::vector<Var<double>>&) {
    Rng mask(5);
    return model.loss(fb.graphs, Var<double>(fb.x.cast<double>()), t, mask).delta;
  };
  const auto res = ag::gradcheck(f, inputs, 1e-6, 1e-5, 1e-8);
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(StorageTarget, ConfigKeysAreReadAndChecked) {
  const Config cfg = Config::parse(
      "data:\n  storage_target: nearest_free\n  storage_gap: 0.02\n  storage_edge_margin: 0\n",
      "t.yaml");
  const auto c = train::CoreTrainConfig::from(cfg);
  EXPECT_EQ(c.storage.target, train::StorageTarget::kNearestFree);
  EXPECT_EQ(train::CoreTrainConfig::from(
                Config::parse("data:\n  storage_target: widest_free\n", "t.yaml"))
                .storage.target,
            train::StorageTarget::kWidestFree);
  EXPECT_DOUBLE_EQ(c.storage.gap, 0.02);
  EXPECT_DOUBLE_EQ(c.storage.edge_margin, 0.0);
  EXPECT_EQ(train::CoreTrainConfig::from(Config::parse("{}", "t.yaml")).storage.target,
            train::StorageTarget::kExpert);
  try {
    train::CoreTrainConfig::from(Config::parse("data:\n  storage_target: random\n", "t.yaml"));
    FAIL() << "an unknown storage_target was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("storage_target"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nerp
