#include "core/half.h"

#include <bit>

namespace nerp {

std::uint16_t float_to_half(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const std::uint16_t sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  const std::uint32_t abs = x & 0x7fffffffu;

  if (abs >= 0x7f800000u) {  // inf or NaN; keep NaN quiet and non-zero
    const std::uint16_t nan_bit = abs > 0x7f800000u ? 0x0200u : 0u;
    return static_cast<std::uint16_t>(sign | 0x7c00u | nan_bit | ((abs >> 13) & 0x03ffu));
  }
  if (abs >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // rounds to inf

  const int exp = static_cast<int>(abs >> 23) - 127;  // unbiased float exponent
  std::uint32_t mant = abs & 0x007fffffu;
  int shift;                    // bits of the float mantissa dropped
  std::uint32_t half_exp_bits;  // biased half exponent, already in place
  if (exp >= -14) {             // normal half
    shift = 13;
    half_exp_bits = static_cast<std::uint32_t>(exp + 15) << 10;
  } else {  // half subnormal (or zero): restore the implicit bit and shift further
    if (exp < -25) return sign;  // below half the smallest subnormal: rounds to zero
    mant |= 0x00800000u;
    shift = 13 + (-14 - exp);
    half_exp_bits = 0;
  }
  std::uint32_t h = half_exp_bits + (mant >> shift);
  const std::uint32_t rest = mant & ((1u << shift) - 1u);
  const std::uint32_t halfway = 1u << (shift - 1);
  // A carry out of the mantissa correctly bumps the exponent (up to inf).
  if (rest > halfway || (rest == halfway && (h & 1u))) ++h;
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1fu;
  std::uint32_t mant = h & 0x03ffu;
  std::uint32_t bits;
  if (exp == 0x1f) {  // inf / NaN
    bits = sign | 0x7f800000u | (mant << 13);
  } else if (exp != 0) {  // normal
    bits = sign | ((exp + 112) << 23) | (mant << 13);
  } else if (mant == 0) {  // zero
    bits = sign;
  } else {  // subnormal: normalise into a float
    int e = -1;
    do {
      ++e;
      mant <<= 1;
    } while ((mant & 0x0400u) == 0);
    bits = sign | (static_cast<std::uint32_t>(112 - e) << 23) | ((mant & 0x03ffu) << 13);
  }
  return std::bit_cast<float>(bits);
}

}  // namespace nerp
