// The lower bound on a problem's moves: objects not at their goal plus the cycles of the spot
// permutation, on hand-made permutations and on sampled scenes.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"
#include "sim/scene.h"
#include "sim/scene_sampler.h"

namespace nerp::sim {
namespace {

TEST(MinMovesLowerBound, HandMadePermutations) {
  EXPECT_EQ(min_moves_lower_bound({}), 0);
  EXPECT_EQ(min_moves_lower_bound({0, 1, 2}), 0);        // identity: nothing to do
  EXPECT_EQ(min_moves_lower_bound({1, 0, 2}), 3);        // a swap: store one, two goal moves
  EXPECT_EQ(min_moves_lower_bound({1, 2, 0}), 4);        // a 3-cycle: 3 + 1
  EXPECT_EQ(min_moves_lower_bound({1, 0, 3, 2}), 6);     // two swaps: 4 + 2
  EXPECT_EQ(min_moves_lower_bound({1, 2, 0, 4, 3}), 7);  // a 3-cycle and a swap: 5 + 2
  EXPECT_EQ(min_moves_lower_bound({-1, 0}), 2);          // a chain to a free spot: no storage
  EXPECT_EQ(min_moves_lower_bound({1, 2, 3, 4, 0}), 6);  // one 5-cycle
  EXPECT_THROW(min_moves_lower_bound({2, 0}), Error);
}

SceneSpec three_spots(const std::vector<int>& sigma) {
  SceneSpec s;
  const std::vector<PlanarPose> spots{{0.1, 0.0, 0.3}, {-0.1, 0.05, 1.0}, {0.0, -0.2, -2.0}};
  for (std::size_t k = 0; k < sigma.size(); ++k) {
    s.shapes.emplace_back();
    s.initial.push_back(spots[k]);
    PlanarPose t = spots[static_cast<std::size_t>(sigma[k])];
    t.yaw = spots[k].yaw;  // targets keep the object's yaw
    s.target.push_back(t);
  }
  return s;
}

TEST(MinMovesLowerBound, TargetsAreMatchedToInitialSpots) {
  EXPECT_EQ(target_spot_owners(three_spots({1, 2, 0})), (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(target_spot_owners(three_spots({0, 2, 1})), (std::vector<int>{0, 2, 1}));
  SceneSpec free = three_spots({1, 0, 2});
  free.target[2] = {0.3, 0.3, 0.0};  // nobody's spot
  EXPECT_EQ(target_spot_owners(free), (std::vector<int>{1, 0, -1}));
  EXPECT_EQ(min_moves_lower_bound(target_spot_owners(free)), 4);  // a swap + one free move
}

TEST(MinMovesLowerBound, SampledScenesAreDerangementsOfTheirSpots) {
  SceneSamplerParams p;
  p.num_objects = 5;
  SceneSampler sampler(p);
  Rng rng(1000);
  for (int i = 0; i < 5; ++i) {
    Rng r = rng.split(static_cast<std::uint64_t>(i));
    const auto scene = sampler.sample(r);
    if (!scene) continue;
    const std::vector<int> owner = target_spot_owners(*scene);
    for (int k = 0; k < 5; ++k) {
      EXPECT_NE(owner[static_cast<std::size_t>(k)], -1);  // every target is a spot
      EXPECT_NE(owner[static_cast<std::size_t>(k)], k);   // nobody starts at its goal
    }
    const int bound = min_moves_lower_bound(owner);
    EXPECT_GE(bound, 6);  // 5 moves and at least one cycle
    EXPECT_LE(bound, 7);  // 5 objects hold at most two cycles
  }
}

}  // namespace
}  // namespace nerp::sim
