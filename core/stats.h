#pragma once
// Summary statistics of samples: the one quantile definition of the project.
#include <vector>

namespace nerp {

// The q-quantile of `values` with linear interpolation between order statistics (numpy's
// default, "type 7"): q = 0.5 is the median, which for an even count is the mean of the two
// middle values.
//   requires: values non-empty and finite, q in [0, 1] (throws nerp::Error otherwise).
double quantile(std::vector<double> values, double q);
inline double median(std::vector<double> values) {
  return quantile(std::move(values), 0.5);
}
double mean(const std::vector<double>& values);  // requires: non-empty (throws otherwise)

}  // namespace nerp
