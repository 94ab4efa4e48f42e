// Element-wise ops with row/column/scalar broadcasting, and the activations.
#include <cmath>

#include "autograd/ops.h"

namespace nerp::ag {
namespace {

// Broadcast shape of a and b, or a ShapeError naming both.
template <typename T>
std::pair<Index, Index> broadcast_shape(const char* op, const MatT<T>& a, const MatT<T>& b) {
  auto dim = [&](Index x, Index y) {
    if (x == y || y == 1) return x;
    if (x == 1) return y;
    throw ShapeError(std::string(op) + ": cannot broadcast " + shape_str(a) + " with " +
                     shape_str(b));
  };
  const Index r = dim(a.rows(), b.rows());
  const Index c = dim(a.cols(), b.cols());
  return {r, c};
}

// m stretched to (r, c) along its size-1 dims.
template <typename T>
MatT<T> expand(const MatT<T>& m, Index r, Index c) {
  if (m.rows() == r && m.cols() == c) return m;
  return m.replicate(r / m.rows(), c / m.cols());
}

// Gradient g of the broadcast result summed back to an input of shape (r, c).
template <typename T>
MatT<T> reduce_to(const MatT<T>& g, Index r, Index c) {
  if (g.rows() == r && g.cols() == c) return g;
  if (r == 1 && c == 1) return MatT<T>::Constant(1, 1, g.sum());
  if (r == 1) return g.colwise().sum();
  return g.rowwise().sum();
}

enum class Kind { Add, Sub, Mul };

template <typename T>
Var<T> binary(Kind kind, const char* name, const Var<T>& a, const Var<T>& b) {
  const auto [r, c] = broadcast_shape(name, a.value(), b.value());
  const bool same = a.rows() == b.rows() && a.cols() == b.cols();
  MatT<T> out;
  if (same) {
    if (kind == Kind::Add) out = a.value() + b.value();
    if (kind == Kind::Sub) out = a.value() - b.value();
    if (kind == Kind::Mul) out = a.value().cwiseProduct(b.value());
  } else {
    const MatT<T> ea = expand(a.value(), r, c), eb = expand(b.value(), r, c);
    if (kind == Kind::Add) out = ea + eb;
    if (kind == Kind::Sub) out = ea - eb;
    if (kind == Kind::Mul) out = ea.cwiseProduct(eb);
  }
  return make_op<T>(std::move(out), {a, b}, [kind, r = r, c = c](Node<T>& self) {
    Node<T>& na = *self.inputs[0];
    Node<T>& nb = *self.inputs[1];
    if (na.requires_grad) {
      if (kind == Kind::Mul)
        na.accumulate(reduce_to<T>(self.grad.cwiseProduct(expand(nb.value, r, c)), na.value.rows(),
                                   na.value.cols()));
      else
        na.accumulate(reduce_to<T>(self.grad, na.value.rows(), na.value.cols()));
    }
    if (nb.requires_grad) {
      if (kind == Kind::Mul)
        nb.accumulate(reduce_to<T>(self.grad.cwiseProduct(expand(na.value, r, c)), nb.value.rows(),
                                   nb.value.cols()));
      else if (kind == Kind::Sub)
        nb.accumulate(-reduce_to<T>(self.grad, nb.value.rows(), nb.value.cols()));
      else
        nb.accumulate(reduce_to<T>(self.grad, nb.value.rows(), nb.value.cols()));
    }
  });
}

}  // namespace

template <typename T>
Var<T> add(const Var<T>& a, const Var<T>& b) {
  return binary(Kind::Add, "add", a, b);
}
template <typename T>
Var<T> sub(const Var<T>& a, const Var<T>& b) {
  return binary(Kind::Sub, "sub", a, b);
}
template <typename T>
Var<T> mul(const Var<T>& a, const Var<T>& b) {
  return binary(Kind::Mul, "mul", a, b);
}

template <typename T>
Var<T> scale(const Var<T>& x, T c) {
  MatT<T> out = x.value() * c;
  return make_op<T>(std::move(out), {x},
                    [c](Node<T>& self) { self.inputs[0]->accumulate(self.grad * c); });
}

template <typename T>
Var<T> relu(const Var<T>& x) {
  MatT<T> out = x.value().cwiseMax(T(0));
  return make_op<T>(std::move(out), {x}, [](Node<T>& self) {
    // The output is positive exactly where the input was, so the output serves as the mask.
    self.inputs[0]->accumulate(
        (self.value.array() > T(0)).select(self.grad.array(), T(0)).matrix());
  });
}

template <typename T>
Var<T> sigmoid(const Var<T>& x) {
  MatT<T> out = x.value().unaryExpr([](T v) {
    // Two branches so exp never overflows.
    if (v >= 0) return T(1) / (T(1) + std::exp(-v));
    const T e = std::exp(v);
    return e / (T(1) + e);
  });
  return make_op<T>(std::move(out), {x}, [](Node<T>& self) {
    self.inputs[0]->accumulate(
        (self.grad.array() * self.value.array() * (T(1) - self.value.array())).matrix());
  });
}

#define NERP_INSTANTIATE(T)                             \
  template Var<T> add<T>(const Var<T>&, const Var<T>&); \
  template Var<T> sub<T>(const Var<T>&, const Var<T>&); \
  template Var<T> mul<T>(const Var<T>&, const Var<T>&); \
  template Var<T> scale<T>(const Var<T>&, T);           \
  template Var<T> relu<T>(const Var<T>&);               \
  template Var<T> sigmoid<T>(const Var<T>&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::ag
