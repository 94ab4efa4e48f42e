#include "plan/storage_search.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "plan/baseline_heuristic.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

// Three discs (radius 3 cm) on a 0.6 x 0.45 table: node 0 is stored while node 1 stands where
// it is and node 2 is imagined at its target (x = 0.2); the target scene is only node 2 there.
struct ThreeDiscs {
  sim::TableSpec table{0.6, 0.45, 0.04};
  Mat nodes = Mat(3, 6);
  std::vector<Mat> clouds;
  CloudGapPairModel gap{0.005, 512};
  CollisionChecker checker{&gap, 0.5, 0.02, 0.005};
  Mat now = Mat::Zero(3, 3);
  Mat node2_at_goal;
  ThreeDiscs() {
    nodes << -0.1f, 0, 0.03f, 0.1f, 0.1f, 0.03f,  //
        0.1f, 0, 0.03f, 0.1f, 0, 0.03f,           //
        0, -0.1f, 0.03f, 0.2f, 0.1f, 0.03f;
    for (Index i = 0; i < 3; ++i)
      clouds.push_back(test::disc_cloud(nodes(i, 0), nodes(i, 1), 0.03f, 0.06f));
    Rng rng(1);
    checker.set_scene(clouds, table, rng);
    node2_at_goal = only_node(now, 2, Vec3(0.2f, 0.2f, 0));
  }
};

// Smallest distance between cloud a shifted by d and cloud b.
float gap_between(const Mat& a, const Vec3& d, const Mat& b) {
  float best = 1e9f;
  for (Index k = 0; k < a.rows(); ++k)
    best = std::min(best, (b.rowwise() - (a.row(k) + d.transpose())).rowwise().norm().minCoeff());
  return best;
}

TEST(StorageSearch, SpotsAreOnTheTableAndClearOfEveryScene) {
  ThreeDiscs s;
  Rng rng(7);
  // Node 2's target covers ~5% of the table: 200 spots would hit it if that scene were ignored.
  for (int trial = 0; trial < 200; ++trial) {
    const std::optional<Vec3> d = find_storage(s.nodes, s.now, 0, {&s.now, &s.node2_at_goal},
                                               s.checker, s.table, StorageSearch{}, rng);
    ASSERT_TRUE(d.has_value()) << trial;
    EXPECT_FLOAT_EQ(d->z(), 0);
    EXPECT_TRUE(s.checker.on_table(0, *d));
    // The pair model's 5 mm gap to node 1 and node 2 where they stand, and to node 2 at its
    // target (its cloud moved by p_T - p_t).
    EXPECT_GE(gap_between(s.clouds[0], *d, s.clouds[1]), 0.005f) << "on node 1";
    EXPECT_GE(gap_between(s.clouds[0], *d, s.clouds[2]), 0.005f) << "on node 2 now";
    const Mat node2_target = s.clouds[2].rowwise() + Vec3(0.2f, 0.2f, 0).transpose();
    EXPECT_GE(gap_between(s.clouds[0], *d, node2_target), 0.005f) << "on node 2's target";
  }
}

TEST(StorageSearch, HonoursTheRejectPredicateAndGivesUp) {
  ThreeDiscs s;
  Rng rng(7);
  // Refuse the left half of the table: every survivor is on the right.
  for (int trial = 0; trial < 10; ++trial) {
    const std::optional<Vec3> d =
        find_storage(s.nodes, s.now, 0, {&s.now}, s.checker, s.table, StorageSearch{}, rng, nullptr,
                     [&](const Vec3& delta) { return s.nodes(0, 0) + delta.x() < 0; });
    ASSERT_TRUE(d.has_value());
    EXPECT_GE(s.nodes(0, 0) + d->x(), 0.0f);
  }
  // Refuse everything: nothing after the rounds, having asked about at most every candidate.
  int asked = 0;
  const auto none = find_storage(s.nodes, s.now, 0, {&s.now}, s.checker, s.table, {8, 3}, rng,
                                 nullptr, [&](const Vec3&) { return ++asked, true; });
  EXPECT_FALSE(none.has_value());
  EXPECT_LE(asked, 8 * 3);
  EXPECT_GT(asked, 0);
  // Bad shapes are errors that name the function.
  const Mat wrong = Mat::Zero(2, 3);
  EXPECT_THROW(find_storage(s.nodes, s.now, 0, {&wrong}, s.checker, s.table, {}, rng), Error);
  EXPECT_THROW(find_storage(s.nodes, s.now, 3, {&s.now}, s.checker, s.table, {}, rng), Error);
}

TEST(StorageSearch, SameStreamSameSpot) {
  ThreeDiscs s;
  Rng a(11), b(11);
  const auto x = find_storage(s.nodes, s.now, 1, {&s.now}, s.checker, s.table, {}, a);
  const auto y = find_storage(s.nodes, s.now, 1, {&s.now}, s.checker, s.table, {}, b);
  ASSERT_TRUE(x && y);
  EXPECT_EQ(*x, *y);
}

}  // namespace
}  // namespace nerp::plan
