// Reductions (sum, mean, row norms) and the shape ops (concat, gather).
#include <cmath>

#include "autograd/ops.h"

namespace nerp::ag {

template <typename T>
Var<T> row_l2_norm(const Var<T>& x) {
  MatT<T> out = x.value().rowwise().norm();
  return make_op<T>(std::move(out), {x}, [](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    // d/dx ||x|| = x / ||x||; at ||x|| = 0 use 0 (PyTorch's subgradient choice).
    MatT<T> g(nx.value.rows(), nx.value.cols());
    for (Index r = 0; r < g.rows(); ++r) {
      const T n = self.value(r, 0);
      if (n > T(0))
        g.row(r) = nx.value.row(r) * (self.grad(r, 0) / n);
      else
        g.row(r).setZero();
    }
    nx.accumulate(g);
  });
}

template <typename T>
Var<T> sum(const Var<T>& x) {
  MatT<T> out = MatT<T>::Constant(1, 1, x.value().sum());
  return make_op<T>(std::move(out), {x}, [](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    nx.accumulate(MatT<T>::Constant(nx.value.rows(), nx.value.cols(), self.grad(0, 0)));
  });
}

template <typename T>
Var<T> mean(const Var<T>& x) {
  NERP_CHECK_SHAPE(x.value().size() > 0, "mean: empty input " + shape_str(x.value()));
  const T n = static_cast<T>(x.value().size());
  MatT<T> out = MatT<T>::Constant(1, 1, x.value().sum() / n);
  return make_op<T>(std::move(out), {x}, [n](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    nx.accumulate(MatT<T>::Constant(nx.value.rows(), nx.value.cols(), self.grad(0, 0) / n));
  });
}

template <typename T>
Var<T> concat_rows(const std::vector<Var<T>>& parts) {
  NERP_CHECK_SHAPE(!parts.empty(), "concat_rows: no parts");
  Index rows = 0;
  for (const auto& p : parts) {
    NERP_CHECK_SHAPE(p.cols() == parts[0].cols(),
                     "concat_rows: part " + shape_str(p.value()) + " does not match " +
                         shape_str(parts[0].value()) + " (expected equal cols)");
    rows += p.rows();
  }
  MatT<T> out(rows, parts[0].cols());
  Index r = 0;
  for (const auto& p : parts) {
    out.middleRows(r, p.rows()) = p.value();
    r += p.rows();
  }
  return make_op<T>(std::move(out), parts, [](Node<T>& self) {
    Index r0 = 0;
    for (auto& in : self.inputs) {
      const Index n = in->value.rows();
      if (in->requires_grad) in->accumulate(self.grad.middleRows(r0, n));
      r0 += n;
    }
  });
}

template <typename T>
Var<T> concat_cols(const std::vector<Var<T>>& parts) {
  NERP_CHECK_SHAPE(!parts.empty(), "concat_cols: no parts");
  Index cols = 0;
  for (const auto& p : parts) {
    NERP_CHECK_SHAPE(p.rows() == parts[0].rows(),
                     "concat_cols: part " + shape_str(p.value()) + " does not match " +
                         shape_str(parts[0].value()) + " (expected equal rows)");
    cols += p.cols();
  }
  MatT<T> out(parts[0].rows(), cols);
  Index c = 0;
  for (const auto& p : parts) {
    out.middleCols(c, p.cols()) = p.value();
    c += p.cols();
  }
  return make_op<T>(std::move(out), parts, [](Node<T>& self) {
    Index c0 = 0;
    for (auto& in : self.inputs) {
      const Index n = in->value.cols();
      if (in->requires_grad) in->accumulate(self.grad.middleCols(c0, n));
      c0 += n;
    }
  });
}

template <typename T>
Var<T> gather_rows(const Var<T>& x, const std::vector<std::int32_t>& idx) {
  const Index n = x.rows();
  MatT<T> out(static_cast<Index>(idx.size()), x.cols());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    NERP_CHECK_SHAPE(idx[k] >= 0 && idx[k] < n, "gather_rows: index " + std::to_string(idx[k]) +
                                                    " out of range for " + shape_str(x.value()));
    out.row(static_cast<Index>(k)) = x.value().row(idx[k]);
  }
  return make_op<T>(std::move(out), {x}, [idx](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    MatT<T> g = MatT<T>::Zero(nx.value.rows(), nx.value.cols());
    for (std::size_t k = 0; k < idx.size(); ++k) g.row(idx[k]) += self.grad.row(k);
    nx.accumulate(g);
  });
}

#define NERP_INSTANTIATE(T)                                   \
  template Var<T> row_l2_norm<T>(const Var<T>&);              \
  template Var<T> sum<T>(const Var<T>&);                      \
  template Var<T> mean<T>(const Var<T>&);                     \
  template Var<T> concat_rows<T>(const std::vector<Var<T>>&); \
  template Var<T> concat_cols<T>(const std::vector<Var<T>>&); \
  template Var<T> gather_rows<T>(const Var<T>&, const std::vector<std::int32_t>&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::ag
