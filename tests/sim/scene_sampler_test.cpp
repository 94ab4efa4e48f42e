#include "sim/scene_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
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

// The paper's sorting task (V-C): families in turn, each object's goal in its family's strip of
// the table (bowls in the left half, mugs in the right), never where it starts.
TEST(SceneSampler, SortTargetsPutEachFamilyInItsStrip) {
  SceneSamplerParams p;
  p.families = {ShapeFamily::kBowl, ShapeFamily::kMug};
  p.shapes.scale = 0.7;
  p.table_size_x = {0.6, 0.6};
  p.table_size_y = {0.45, 0.45};
  p.target_layout = TargetLayout::kSort;
  SceneSampler sampler(p);
  Rng rng(7);
  int made = 0, goals_on_starts = 0;
  for (int k = 0; k < 20; ++k) {
    const auto scene = sampler.sample(rng);
    if (!scene) continue;
    ++made;
    expect_valid(*scene, scene->initial, p);
    expect_valid(*scene, scene->target, p);
    for (int i = 0; i < scene->size(); ++i) {
      const Shape& s = scene->shapes[static_cast<std::size_t>(i)];
      const PlanarPose& goal = scene->target[static_cast<std::size_t>(i)];
      EXPECT_EQ(s.family, p.families[static_cast<std::size_t>(i % 2)]);
      // Strip edges: the left half ends at x = 0; the footprint's radius bounds its extent.
      if (i % 2 == 0)
        EXPECT_LE(goal.x + s.radius, 1e-9) << "bowl " << i;
      else
        EXPECT_GE(goal.x - s.radius, -1e-9) << "mug " << i;
      const PlanarPose& start = scene->initial[static_cast<std::size_t>(i)];
      EXPECT_GE(std::hypot(goal.x - start.x, goal.y - start.y), kSortMinMove);
      EXPECT_EQ(goal.yaw, start.yaw);
      World w = build_world(*scene, scene->initial);
      w.set_pose(i + 1, goal);
      goals_on_starts += w.colliding_with(i + 1).empty() ? 0 : 1;
    }
  }
  EXPECT_GE(made, 18);
  // Goals are not other objects' spots, but on a crowded table many are occupied at the start.
  EXPECT_GT(goals_on_starts, 0);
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
  p = {};
  p.target_layout = TargetLayout::kSort;
  p.families = {ShapeFamily::kMug};
  EXPECT_EQ(message(p),
            "scene.target_layout: sort needs at least two families and one object of each, got 1 "
            "families for 5 objects");
}

}  // namespace
}  // namespace nerp::sim
