#include "sim/scene_sampler.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"

namespace nerp::sim {
namespace {

// Asserts that an arrangement is collision-free (with the sampler's gap) and on the table.
void expect_valid(const SceneSpec& s, const std::vector<PlanarPose>& poses,
                  const SceneSamplerParams& p) {
  World w = build_world(s, poses);
  for (int a = 1; a <= s.size(); ++a) {
    EXPECT_TRUE(w.on_table(a, p.edge_margin)) << "object " << a - 1;
    for (int b = a + 1; b <= s.size(); ++b) {
      EXPECT_GT(w.distance(a, b), p.min_gap - kContactTolerance) << a - 1 << " vs " << b - 1;
    }
  }
}

TEST(SceneSampler, ScenesAreValidDerangements) {
  SceneSamplerParams p;
  p.families.assign(std::begin(kAllFamilies), std::end(kAllFamilies));
  SceneSampler sampler(p);
  Rng rng(2024);
  int made = 0;
  for (int k = 0; k < 30; ++k) {
    const auto scene = sampler.sample(rng);
    if (!scene) continue;
    ++made;
    ASSERT_EQ(scene->size(), 5);
    expect_valid(*scene, scene->initial, p);
    expect_valid(*scene, scene->target, p);
    // Every goal is another object's start (a derangement of the placements) ...
    std::set<int> used;
    for (int i = 0; i < 5; ++i) {
      int src = -1;
      for (int j = 0; j < 5; ++j)
        if (scene->target[i].x == scene->initial[j].x && scene->target[i].y == scene->initial[j].y)
          src = j;
      ASSERT_GE(src, 0);
      EXPECT_NE(src, i);
      used.insert(src);
      EXPECT_EQ(scene->target[i].yaw, scene->initial[i].yaw);  // translation-only moves
    }
    EXPECT_EQ(used.size(), 5u);
    // ... so at the start every goal is occupied.
    World w = build_world(*scene, scene->initial);
    for (int i = 0; i < 5; ++i) {
      w.set_pose(i + 1, scene->target[i]);
      EXPECT_FALSE(w.colliding_with(i + 1).empty());
      w.set_pose(i + 1, scene->initial[i]);
    }
  }
  EXPECT_GE(made, 25);
  EXPECT_EQ(sampler.stats().problems, 30);
  EXPECT_EQ(sampler.stats().failures, 30 - made);
}

TEST(SceneSampler, SameSeedSameScene) {
  SceneSampler a{SceneSamplerParams{}}, b{SceneSamplerParams{}};
  Rng ra(99), rb(99);
  for (int k = 0; k < 3; ++k) {
    const auto sa = a.sample(ra), sb = b.sample(rb);
    ASSERT_EQ(sa.has_value(), sb.has_value());
    if (!sa) continue;
    EXPECT_EQ(sa->table.size_x, sb->table.size_x);
    ASSERT_EQ(sa->size(), sb->size());
    for (int i = 0; i < sa->size(); ++i) {
      EXPECT_EQ(sa->shapes[i].params, sb->shapes[i].params);
      EXPECT_EQ(sa->initial[i], sb->initial[i]);
      EXPECT_EQ(sa->target[i], sb->target[i]);
    }
  }
}

TEST(SceneSampler, ImpossibleTargetsFailInsteadOfHanging) {
  // Eight objects on a small table with a big gap: rarely or never possible; must return.
  SceneSamplerParams p;
  p.num_objects = 8;
  p.table_size_x = {0.3, 0.3};
  p.table_size_y = {0.3, 0.3};
  p.min_gap = 0.02;
  p.layout_attempts = 3;
  p.target_attempts = 3;
  p.placement_attempts = 30;
  SceneSampler sampler(p);
  Rng rng(1);
  for (int k = 0; k < 3; ++k) sampler.sample(rng);
  EXPECT_EQ(sampler.stats().problems, 3);
  EXPECT_GT(sampler.stats().failures, 0);
}

TEST(SceneSampler, DerangementHasNoFixedPoints) {
  Rng rng(4);
  for (int n = 2; n <= 8; ++n) {
    for (int t = 0; t < 50; ++t) {
      const std::vector<int> d = random_derangement(n, rng);
      std::set<int> s(d.begin(), d.end());
      EXPECT_EQ(static_cast<int>(s.size()), n);
      for (int i = 0; i < n; ++i) EXPECT_NE(d[i], i);
    }
  }
}

TEST(SceneSampler, BadParametersNameFieldAndValue) {
  auto message = [](const SceneSamplerParams& p) {
    try {
      SceneSampler s(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SceneSamplerParams p;
  p.num_objects = 9;
  EXPECT_EQ(message(p), "scene.num_objects: expected an integer in [2, 8], got 9");
  p = {};
  p.table_size_x = {-0.5, 0.8};
  EXPECT_EQ(message(p), "scene.table_size_x: expected 0 < lo <= hi metres, got [-0.5, 0.8]");
  p = {};
  p.num_objects = 8;
  p.table_size_x = {0.15, 0.15};
  p.table_size_y = {0.15, 0.15};
  const std::string m = message(p);
  EXPECT_NE(m.find("scene.num_objects: 8 objects cannot fit"), std::string::npos) << m;
  EXPECT_NE(m.find("table_size_x.hi = 0.15"), std::string::npos) << m;
  p = {};
  p.min_gap = -0.01;
  EXPECT_EQ(message(p), "scene.min_gap: expected >= 0 metres, got -0.01");
}

}  // namespace
}  // namespace nerp::sim
