#pragma once
// Central-difference gradient check in double precision.
//
// requires: f maps the inputs to a (1, 1) Var<double>; inputs are requires_grad leaves.
// ensures:  returns the worst element (largest |analytic - numeric| - (atol + rtol |numeric|));
//           ok is true when every element satisfies allclose(analytic, numeric, rtol, atol).
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "autograd/variable.h"

namespace nerp::ag {

struct GradcheckResult {
  bool ok = true;
  double worst_excess = -1e300;  // max over elements of |a - n| - (atol + rtol |n|)
  std::string report;            // the worst element, for test failure messages
};

inline GradcheckResult gradcheck(const std::function<Var<double>(std::vector<Var<double>>&)>& f,
                                 std::vector<Var<double>> inputs, double eps = 1e-6,
                                 double rtol = 1e-6, double atol = 1e-9) {
  for (auto& v : inputs) v.zero_grad();
  Var<double> out = f(inputs);
  out.backward();
  GradcheckResult res;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    Var<double>& v = inputs[k];
    const MatD analytic = v.has_grad() ? v.grad() : MatD::Zero(v.rows(), v.cols());
    for (Index i = 0; i < v.value().size(); ++i) {
      double& x = v.mutable_value().data()[i];
      const double x0 = x;
      double plus, minus;
      {
        NoGradGuard g;
        x = x0 + eps;
        plus = f(inputs).item();
        x = x0 - eps;
        minus = f(inputs).item();
      }
      x = x0;
      const double numeric = (plus - minus) / (2 * eps);
      const double a = analytic.data()[i];
      const double excess = std::abs(a - numeric) - (atol + rtol * std::abs(numeric));
      if (excess > res.worst_excess) {
        res.worst_excess = excess;
        std::ostringstream s;
        s << "input " << k << " element " << i << ": analytic " << a << " numeric " << numeric;
        res.report = s.str();
      }
      if (excess > 0) res.ok = false;
    }
  }
  return res;
}

}  // namespace nerp::ag
