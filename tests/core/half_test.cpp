// float <-> IEEE half conversion: known bit patterns, exhaustive round trip, ties to even.
#include "core/half.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace nerp {
namespace {

TEST(Half, KnownValues) {
  EXPECT_EQ(float_to_half(0.0f), 0x0000);
  EXPECT_EQ(float_to_half(-0.0f), 0x8000);
  EXPECT_EQ(float_to_half(1.0f), 0x3c00);
  EXPECT_EQ(float_to_half(-2.0f), 0xc000);
  EXPECT_EQ(float_to_half(0.5f), 0x3800);
  EXPECT_EQ(float_to_half(65504.0f), 0x7bff);  // largest finite half
  EXPECT_EQ(float_to_half(0.1f), 0x2e66);
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -14)), 0x0400);  // smallest normal
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -24)), 0x0001);  // smallest subnormal
  EXPECT_EQ(float_to_half(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(float_to_half(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(float_to_half(1e10f), 0x7c00);
  EXPECT_EQ(float_to_half(1e-10f), 0x0000);
  const std::uint16_t nan = float_to_half(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(nan & 0x7c00, 0x7c00);
  EXPECT_NE(nan & 0x03ff, 0);
  EXPECT_TRUE(std::isnan(half_to_float(nan)));
  EXPECT_EQ(half_to_float(0x3c00), 1.0f);
  EXPECT_EQ(half_to_float(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(half_to_float(0x03ff), std::ldexp(1023.0f, -24));  // largest subnormal
  EXPECT_EQ(half_to_float(0x7bff), 65504.0f);
  EXPECT_TRUE(std::signbit(half_to_float(0x8000)));
}

TEST(Half, EveryHalfRoundTripsExactly) {
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    const float f = half_to_float(static_cast<std::uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(half_to_float(float_to_half(f)))) << h;
      continue;
    }
    ASSERT_EQ(float_to_half(f), h) << "half 0x" << std::hex << h << " = " << f;
  }
}

TEST(Half, RoundsToNearestWithTiesToEven) {
  // Between every pair of adjacent finite halves (subnormals included) the midpoint is exactly
  // a float: it must go to the even neighbour, and a hair either side to the nearer one.
  for (std::uint32_t h = 0; h < 0x7bff; ++h) {
    const float a = half_to_float(static_cast<std::uint16_t>(h));
    const float b = half_to_float(static_cast<std::uint16_t>(h + 1));
    const float mid = (a + b) / 2;  // exact: halves have 11 significant bits, floats 24
    const std::uint32_t even = (h % 2 == 0) ? h : h + 1;
    ASSERT_EQ(float_to_half(mid), even) << "between 0x" << std::hex << h << " and next";
    ASSERT_EQ(float_to_half(std::nextafter(mid, 0.0f)), h);
    ASSERT_EQ(float_to_half(std::nextafter(mid, 1e9f)), h + 1);
    ASSERT_EQ(float_to_half(-mid), even | 0x8000);
  }
  // Above the largest half: below 65520 rounds down to 65504, from 65520 (a tie, odd) to inf.
  EXPECT_EQ(float_to_half(65519.0f), 0x7bff);
  EXPECT_EQ(float_to_half(65520.0f), 0x7c00);
}

}  // namespace
}  // namespace nerp
