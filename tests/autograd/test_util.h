#pragma once
// Helpers shared by the autograd tests.
#include "autograd/ops.h"
#include "core/rng.h"

namespace nerp::test {

inline MatD random_mat(Rng& rng, Index r, Index c, double lo = -1, double hi = 1) {
  MatD m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = rng.uniform(lo, hi);
  return m;
}

// Values bounded away from 0 (for ops with a kink there, e.g. relu).
inline MatD away_from_zero(Rng& rng, Index r, Index c) {
  MatD m(r, c);
  for (Index i = 0; i < m.size(); ++i) {
    const double v = rng.uniform(0.05, 1.0);
    m.data()[i] = rng.bernoulli(0.5) ? v : -v;
  }
  return m;
}

// Reduces any output to a scalar with fixed random weights, so every output element's gradient
// is checked (a plain sum would hide errors that cancel).
inline ag::Var<double> weighted_sum(const ag::Var<double>& out, std::uint64_t seed = 99) {
  Rng rng(seed);
  return ag::sum(ag::mul(out, ag::Var<double>(random_mat(rng, out.rows(), out.cols()))));
}

}  // namespace nerp::test
