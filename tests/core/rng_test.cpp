// Rng: reproducibility, independence of split streams, checkpointable state, distributions.
#include "core/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "support/test_util.h"

namespace nerp {
namespace {

std::vector<std::uint64_t> draw(Rng& r, int n) {
  std::vector<std::uint64_t> v;
  for (int i = 0; i < n; ++i) v.push_back(r.next_u64());
  return v;
}

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  const auto va = draw(a, 100);
  EXPECT_EQ(va, draw(b, 100));
  EXPECT_NE(va, draw(c, 100));
}

TEST(Rng, SplitDependsOnlyOnSeedPathNotOnParentDraws) {
  Rng parent(7);
  Rng before = parent.split("dropout");
  draw(parent, 1000);  // the parent moves on; its children must not
  Rng after = parent.split("dropout");
  EXPECT_EQ(draw(before, 50), draw(after, 50));
  // Nested and numeric keys are deterministic too.
  Rng x = Rng(7).split("a").split(3), y = Rng(7).split("a").split(3);
  EXPECT_EQ(draw(x, 20), draw(y, 20));
}

TEST(Rng, SplitStreamsDifferFromEachOtherAndFromParent) {
  Rng parent(7);
  Rng a = parent.split("a"), b = parent.split("b"), k0 = parent.split(0), k1 = parent.split(1);
  const auto vp = draw(parent, 20), va = draw(a, 20), vb = draw(b, 20);
  EXPECT_NE(va, vb);
  EXPECT_NE(va, vp);
  EXPECT_NE(draw(k0, 20), draw(k1, 20));
}

TEST(Rng, StateRoundTripContinuesTheSameSequence) {
  Rng a = Rng(123).split("data");
  draw(a, 37);
  const std::string s = a.state();
  const auto expected = draw(a, 100);

  Rng b(0);
  b.set_state(s);
  EXPECT_EQ(b.key(), Rng(123).split("data").key());
  EXPECT_EQ(draw(b, 100), expected);
  // Children of the restored stream match children of the original.
  Rng c(0);
  c.set_state(s);
  Rng ca = c.split("x"), aa = Rng(123).split("data").split("x");
  EXPECT_EQ(draw(ca, 10), draw(aa, 10));
}

TEST(Rng, MalformedStateIsAnErrorAndLeavesTheStreamUnchanged) {
  Rng r(5);
  const std::string good = r.state();
  EXPECT_ERROR_HAS(r.set_state(""), "RNG state", "expected 5 words");
  EXPECT_ERROR_HAS(r.set_state("0123"), "expected 5 words");
  EXPECT_ERROR_HAS(r.set_state(good.substr(0, good.size() - 1)), "expected 5 words");
  EXPECT_ERROR_HAS(r.set_state(good + " 00"), "trailing text");
  std::string bad_hex = good;
  bad_hex[3] = 'g';
  EXPECT_ERROR_HAS(r.set_state(bad_hex), "hex");
  const std::string zero(16, '0');
  EXPECT_ERROR_HAS(
      r.set_state(good.substr(0, 16) + " " + zero + " " + zero + " " + zero + " " + zero),
      "all-zero");
  EXPECT_EQ(r.state(), good);
}

TEST(Rng, BelowStaysInRangeAndIsRoughlyUniform) {
  Rng r(9);
  constexpr int kBins = 7, kDraws = 70'000;
  int counts[kBins] = {};
  for (int i = 0; i < kDraws; ++i) {
    const std::uint64_t v = r.below(kBins);
    ASSERT_LT(v, static_cast<std::uint64_t>(kBins));
    ++counts[v];
  }
  // Expected 10000 per bin, sd ~93; 5% is > 5 sd.
  for (int c : counts) EXPECT_NEAR(c, kDraws / kBins, 500);
  EXPECT_EQ(r.below(1), 0u);
  EXPECT_ERROR_HAS(r.below(0), "positive");
  // A range that does not divide 2^64 (worst case for modulo bias) still stays in range.
  const std::uint64_t n = (std::uint64_t{1} << 63) + 1;
  for (int i = 0; i < 1000; ++i) ASSERT_LT(r.below(n), n);
}

TEST(Rng, UniformIsInRangeWithMeanOneHalf) {
  Rng r(11);
  double sum = 0;
  for (int i = 0; i < 100'000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100'000, 0.5, 0.005);  // sd of the mean ~0.0009
  for (int i = 0; i < 1000; ++i) {
    const double v = r.uniform(-2.0, 3.0);
    ASSERT_GE(v, -2.0);
    ASSERT_LT(v, 3.0);
  }
}

TEST(Rng, NormalHasMeanZeroVarianceOne) {
  Rng r(13);
  constexpr int kN = 100'000;
  double sum = 0, sum2 = 0;
  int beyond3 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = r.normal();
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    beyond3 += std::abs(x) > 3;
  }
  const double mean = sum / kN, var = sum2 / kN - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.02);           // sd of the mean ~0.003
  EXPECT_NEAR(var, 1.0, 0.03);            // sd of the variance ~0.0045
  EXPECT_NEAR(beyond3, kN * 0.0027, 80);  // tails: 270 expected, sd ~16
}

TEST(Rng, ShuffleIsAPermutationAndReproducible) {
  std::vector<int> a(50), b;
  for (int i = 0; i < 50; ++i) a[i] = i;
  b = a;
  Rng r1(3), r2(3);
  r1.shuffle(a);
  r2.shuffle(b);
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sorted[i], i);
  int fixed = 0;
  for (int i = 0; i < 50; ++i) fixed += a[i] == i;
  EXPECT_LT(fixed, 10);  // it actually moved things
}

}  // namespace
}  // namespace nerp
