#pragma once
// IEEE 754 binary16 ("half", safetensors F16) <-> float32, bit-exact and portable (no _Float16).
#include <cstdint>

namespace nerp {

// Rounds to nearest, ties to even, as hardware conversions do. Values above the half range
// become +-inf, tiny values become half subnormals or +-0, NaN stays a (quiet) NaN.
std::uint16_t float_to_half(float f);
// Exact: every half is representable as a float.
float half_to_float(std::uint16_t h);

}  // namespace nerp
