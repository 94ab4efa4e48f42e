// Training samples with feature-based alignment (data.alignment: features): the same samples as
// the oracle's when the descriptors tell the objects apart, skipped and counted steps otherwise.
#include <gtest/gtest.h>

#include <map>

#include "core/config.h"
#include "core/error.h"
#include "train/core_train_config.h"
#include "train/dataset_samples.h"

namespace nerp {
namespace {

// How an object looks: a uniformly coloured box of `size` (x, y, z), metres.
struct Look {
  Eigen::Vector3f colour;  // in [0, 1]
  Vec3 size;
};

const std::map<std::int32_t, Look> kLooks{
    {1, {{0.9f, 0.1f, 0.1f}, Vec3(0.06f, 0.04f, 0.05f)}},   // red, medium
    {2, {{0.1f, 0.8f, 0.2f}, Vec3(0.04f, 0.04f, 0.12f)}},   // green, tall
    {3, {{0.15f, 0.2f, 0.9f}, Vec3(0.10f, 0.08f, 0.02f)}},  // blue, flat
    {4, {{0.9f, 0.85f, 0.1f}, Vec3(0.03f, 0.03f, 0.03f)}},  // yellow, small
};

constexpr int kSide = 4;  // points per axis: kSide^3 per object cloud

// A view holding, in the given order, object id at centre (on the table) looking like
// looks.at(id) — or like looks.at(look_of[id]) when that is given.
sim::Observation view(const std::vector<std::pair<std::int32_t, Vec3>>& objects,
                      const std::map<std::int32_t, std::int32_t>& look_of = {}) {
  sim::Observation o;
  const int per = kSide * kSide * kSide;
  o.xyz.resize(static_cast<Index>(objects.size()) * per, 3);
  o.rgb.resize(o.xyz.rows(), 3);
  for (std::size_t j = 0; j < objects.size(); ++j) {
    const auto [id, centre] = objects[j];
    const Look& look = kLooks.at(look_of.count(id) ? look_of.at(id) : id);
    o.instance_ids.push_back(id);
    o.visible_points.push_back(per);
    int q = 0;
    for (int x = 0; x < kSide; ++x)
      for (int y = 0; y < kSide; ++y)
        for (int z = 0; z < kSide; ++z, ++q) {
          const Vec3 f(x / (kSide - 1.0f) - 0.5f, y / (kSide - 1.0f) - 0.5f, z / (kSide - 1.0f));
          const Index row = static_cast<Index>(j) * per + q;
          o.xyz.row(row) = (centre + look.size.cwiseProduct(f)).transpose();
          // Lambert-like shading: brightness varies over the object, hue does not.
          const float shade = 0.6f + 0.4f * static_cast<float>(z) / (kSide - 1);
          for (int c = 0; c < 3; ++c)
            o.rgb(row, c) = static_cast<std::uint8_t>(std::lround(255 * shade * look.colour(c)));
        }
  }
  return o;
}

sim::ExpertStep step(int object, Vec3 t, bool goal) {
  sim::ExpertStep s;
  s.object = object;
  s.translation = t.cast<double>();
  s.to_goal = goal;
  return s;
}

// Objects 1 and 2 swap places through storage; 3 is at its goal. The target view stores the
// objects in another order than the current views (3, 1, 2).
sim::Problem swap_problem(const std::map<std::int32_t, std::int32_t>& target_look_of = {}) {
  const Vec3 a(0.1f, 0, 0), b(-0.1f, 0, 0), c(0, 0.2f, 0), storage(0, -0.2f, 0);
  sim::Problem p;
  p.index = 7;
  p.success = true;
  p.steps = {step(0, storage - a, false), step(1, a - b, true), step(0, b - storage, true)};
  p.observations = {view({{1, a}, {2, b}, {3, c}}), view({{3, c}, {1, b}, {2, a}}, target_look_of),
                    view({{1, storage}, {2, b}, {3, c}}), view({{1, storage}, {2, a}, {3, c}}),
                    view({{1, b}, {2, a}, {3, c}})};
  return p;
}

train::SampleOptions features() {
  train::SampleOptions o;
  o.alignment = train::SampleAlignment::kFeatures;
  return o;
}

TEST(FeatureSamples, MatchTheOraclesOnDistinctObjects) {
  const sim::Problem p = swap_problem();
  std::vector<train::CoreSample> oracle, feat;
  train::SampleStats so, sf;
  train::append_samples(p, oracle, so);
  train::append_samples(p, feat, sf, features());
  ASSERT_EQ(oracle.size(), 3u);
  ASSERT_EQ(feat.size(), oracle.size());
  for (std::size_t i = 0; i < oracle.size(); ++i) {
    EXPECT_EQ(feat[i].nodes, oracle[i].nodes) << "sample " << i;
    EXPECT_EQ(feat[i].selected, oracle[i].selected) << "sample " << i;
    EXPECT_EQ(feat[i].delta, oracle[i].delta);
    EXPECT_EQ(feat[i].goal, oracle[i].goal);
    EXPECT_EQ(feat[i].problem, 7);
  }
  // The permuted target order did not leak into the nodes: node 0 is object 1 in both views.
  EXPECT_TRUE((feat[0].nodes.block<1, 3>(0, 3).isApprox(Vec3(-0.1f, 0, 0.025f).transpose())));
  EXPECT_EQ(sf.samples, 3);
  EXPECT_EQ(sf.unmatched_moved + sf.mismatched_moved + sf.mismatched_nodes, 0);
}

TEST(FeatureSamples, MispairedAndUnmatchedMovedObjectsAreSkippedAndCounted) {
  // In the target view objects 1 and 2 look like each other: features pair them crosswise.
  {
    const sim::Problem p = swap_problem({{1, 2}, {2, 1}});
    std::vector<train::CoreSample> out;
    train::SampleStats s;
    train::append_samples(p, out, s, features());
    EXPECT_EQ(out.size(), 0u);  // every step moves object 1 or 2
    EXPECT_EQ(s.mismatched_moved, 3);
  }
  // Object 1 looks like nothing of the current view in the target: left unmatched.
  {
    const sim::Problem p = swap_problem({{1, 4}});
    std::vector<train::CoreSample> out;
    train::SampleStats s;
    train::append_samples(p, out, s, features());
    EXPECT_EQ(s.unmatched_moved, 2);  // steps 0 and 2 move object 1
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].nodes.rows(), 2);  // objects 2 and 3 only
    EXPECT_EQ(out[0].selected, 0);      // object 2
    EXPECT_EQ(s.mismatched_nodes, 0);
  }
}

TEST(FeatureSamples, ConfigSelectsTheAlignment) {
  Config cfg =
      Config::parse("data:\n  alignment: features\n  features: {max_cost: 0.3}\n", "t.yaml");
  const auto c = train::CoreTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  EXPECT_EQ(c.samples.alignment, train::SampleAlignment::kFeatures);
  EXPECT_DOUBLE_EQ(c.samples.features.max_cost, 0.3);
  Config bad = Config::parse("data:\n  alignment: ids\n", "bad.yaml");
  try {
    train::CoreTrainConfig::from(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data.alignment"), std::string::npos) << e.what();
  }
  Config zero = Config::parse(
      "data:\n  features: {weight_hue_sat: 0, weight_value: 0, "
      "weight_shape: 0}\n",
      "zero.yaml");
  EXPECT_THROW(train::CoreTrainConfig::from(zero), Error);
}

}  // namespace
}  // namespace nerp
