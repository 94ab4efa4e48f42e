#include "core/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/error.h"

namespace nerp {

double quantile(std::vector<double> values, double q) {
  NERP_CHECK(!values.empty(), "quantile: expected at least one value");
  NERP_CHECK(q >= 0 && q <= 1, "quantile: q " + std::to_string(q) + " is not in [0, 1]");
  for (double v : values)
    NERP_CHECK(std::isfinite(v), "quantile: expected finite values, got " + std::to_string(v));
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return values[lo] + f * (values[hi] - values[lo]);
}

double mean(const std::vector<double>& values) {
  NERP_CHECK(!values.empty(), "mean: expected at least one value");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace nerp
