// Binary cross-entropy, on logits (stable) and on probabilities (PyTorch's BCELoss).
#include <algorithm>
#include <cmath>

#include "autograd/ops.h"

namespace nerp::ag {
namespace {

template <typename T>
void check_targets(const char* op, const Var<T>& x, const MatT<T>& targets) {
  NERP_CHECK_SHAPE(x.cols() == 1 && targets.rows() == x.rows() && targets.cols() == 1,
                   std::string(op) + ": expected input (N, 1) and targets (N, 1), got " +
                       shape_str(x.value()) + " and " + shape_str(targets));
  NERP_CHECK_SHAPE(x.rows() > 0, std::string(op) + ": empty input");
}

template <typename T>
T stable_sigmoid(T v) {
  if (v >= 0) return T(1) / (T(1) + std::exp(-v));
  const T e = std::exp(v);
  return e / (T(1) + e);
}

}  // namespace

template <typename T>
Var<T> bce_with_logits(const Var<T>& logits, const MatT<T>& targets, const MatT<T>* weights) {
  check_targets("bce_with_logits", logits, targets);
  const Index n = logits.rows();
  MatT<T> w = weights ? *weights : MatT<T>::Constant(n, 1, T(1) / static_cast<T>(n));
  NERP_CHECK_SHAPE(w.rows() == n && w.cols() == 1, "bce_with_logits: weights " + shape_str(w) +
                                                       " do not match logits " +
                                                       shape_str(logits.value()));
  T total = 0;
  for (Index i = 0; i < n; ++i) {
    const T x = logits.value()(i, 0), y = targets(i, 0);
    total += w(i, 0) * (std::max(x, T(0)) - x * y + std::log1p(std::exp(-std::abs(x))));
  }
  return make_op<T>(
      MatT<T>::Constant(1, 1, total), {logits}, [targets, w = std::move(w)](Node<T>& self) {
        Node<T>& nx = *self.inputs[0];
        MatT<T> g(nx.value.rows(), 1);
        for (Index i = 0; i < g.rows(); ++i)
          g(i, 0) = self.grad(0, 0) * w(i, 0) * (stable_sigmoid(nx.value(i, 0)) - targets(i, 0));
        nx.accumulate(g);
      });
}

template <typename T>
Var<T> bce(const Var<T>& probs, const MatT<T>& targets) {
  check_targets("bce", probs, targets);
  const Index n = probs.rows();
  T total = 0;
  for (Index i = 0; i < n; ++i) {
    const T p = probs.value()(i, 0), y = targets(i, 0);
    NERP_CHECK(p >= T(0) && p <= T(1),
               "bce: probabilities must be in [0, 1], got " + std::to_string(p));
    // PyTorch clamps each log at -100 so p = 0 or 1 gives a finite loss.
    total -= y * std::max(std::log(p), T(-100)) + (T(1) - y) * std::max(std::log1p(-p), T(-100));
  }
  const T inv_n = T(1) / static_cast<T>(n);
  return make_op<T>(
      MatT<T>::Constant(1, 1, total * inv_n), {probs}, [targets, inv_n](Node<T>& self) {
        Node<T>& np = *self.inputs[0];
        MatT<T> g(np.value.rows(), 1);
        for (Index i = 0; i < g.rows(); ++i) {
          const T p = np.value(i, 0), y = targets(i, 0);
          g(i, 0) = self.grad(0, 0) * inv_n * (p - y) / std::max(p * (T(1) - p), T(1e-12));
        }
        np.accumulate(g);
      });
}

#define NERP_INSTANTIATE(T)                                                          \
  template Var<T> bce_with_logits<T>(const Var<T>&, const MatT<T>&, const MatT<T>*); \
  template Var<T> bce<T>(const Var<T>&, const MatT<T>&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::ag
