#pragma once
// Helpers shared by the nn tests.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/safetensors.h"
#include "nn/nerp_model.h"

namespace nerp::test {

// A NeRP model small enough for gradchecks and fixtures, with the paper's structure.
inline nn::NerpNetConfig small_config() {
  nn::NerpNetConfig c;
  c.hidden = 8;
  c.selector_hidden = {8, 6};
  c.delta_hidden = {8, 7, 6, 5};
  c.goal_hidden = {8, 6};
  return c;
}

// A tensor of a fixture file as a (rows, cols) matrix; 1-D tensors become one row.
template <typename T>
MatT<T> fixture_matrix(const safetensors::File& f, const std::string& name) {
  auto it = f.tensors.find(name);
  if (it == f.tensors.end()) throw Error("fixture has no tensor '" + name + "'");
  const auto& s = it->second.shape;
  const Index rows = s.size() >= 2 ? s[0] : 1;
  const Index cols = s.empty() ? 1 : s.back();
  return safetensors::to_matrix<T>(it->second, rows, cols, name);
}

// Per element |a - b| <= rtol |b| + atol_scale * max|B|: relative to each element and to the
// tensor's scale (elements near zero after cancellation are judged against the scale).
template <typename A, typename B>
void expect_close(const A& actual, const B& expected, double rtol, double atol_scale,
                  const std::string& what) {
  ASSERT_EQ(actual.rows(), expected.rows()) << what;
  ASSERT_EQ(actual.cols(), expected.cols()) << what;
  const double scale = expected.template cast<double>().cwiseAbs().maxCoeff();
  double worst = 0;
  Index worst_i = 0;
  for (Index i = 0; i < actual.size(); ++i) {
    const double a = static_cast<double>(actual.data()[i]);
    const double b = static_cast<double>(expected.data()[i]);
    const double excess = std::abs(a - b) - (rtol * std::abs(b) + atol_scale * scale);
    if (excess > worst) {
      worst = excess;
      worst_i = i;
    }
  }
  EXPECT_LE(worst, 0.0) << what << ": element " << worst_i << " is " << actual.data()[worst_i]
                        << ", expected " << expected.data()[worst_i];
}

}  // namespace nerp::test
