// matmul and linear: the GEMMs, where nearly all of the time goes (core/gemm.h picks the kernel).
#include "autograd/ops.h"

#include <atomic>

namespace nerp::ag {
namespace {
std::atomic<std::int64_t> g_flops{0};
}  // namespace

void count_gemm_flops(Index m, Index k, Index n) {
  g_flops.fetch_add(2 * m * k * n, std::memory_order_relaxed);
}

std::int64_t gemm_flops() {
  return g_flops.load(std::memory_order_relaxed);
}
void reset_gemm_flops() {
  g_flops.store(0, std::memory_order_relaxed);
}

template <typename T>
Var<T> matmul(const Var<T>& a, const Var<T>& b) {
  NERP_CHECK_SHAPE(a.cols() == b.rows(), "matmul: cannot multiply " + shape_str(a.value()) +
                                             " by " + shape_str(b.value()));
  MatT<T> out(a.rows(), b.cols());
  gemm<T>(a.value(), Op::kNone, b.value(), Op::kNone, out);
  count_gemm_flops(a.rows(), a.cols(), b.cols());
  return make_op<T>(std::move(out), {a, b}, [](Node<T>& self) {
    Node<T>& na = *self.inputs[0];
    Node<T>& nb = *self.inputs[1];
    if (na.requires_grad) {
      na.accumulate_product(self.grad, Op::kNone, nb.value, Op::kTranspose);
      count_gemm_flops(na.value.rows(), self.grad.cols(), na.value.cols());
    }
    if (nb.requires_grad) {
      nb.accumulate_product(na.value, Op::kTranspose, self.grad, Op::kNone);
      count_gemm_flops(nb.value.rows(), na.value.rows(), nb.value.cols());
    }
  });
}

template <typename T>
Var<T> linear(const Var<T>& x, const Var<T>& w, const Var<T>& b) {
  NERP_CHECK_SHAPE(x.cols() == w.cols(), "linear: input " + shape_str(x.value()) +
                                             " does not match weight " + shape_str(w.value()) +
                                             " (expected input cols == weight cols)");
  const bool has_bias = b.defined();
  if (has_bias)
    NERP_CHECK_SHAPE(b.rows() == 1 && b.cols() == w.rows(),
                     "linear: bias " + shape_str(b.value()) + " does not match weight " +
                         shape_str(w.value()) + " (expected (1, out))");
  MatT<T> out(x.rows(), w.rows());
  gemm<T>(x.value(), Op::kNone, w.value(), Op::kTranspose, out);
  count_gemm_flops(x.rows(), x.cols(), w.rows());
  if (has_bias) out.rowwise() += b.value().row(0);
  std::vector<Var<T>> inputs{x, w};
  if (has_bias) inputs.push_back(b);
  return make_op<T>(std::move(out), std::move(inputs), [has_bias](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    Node<T>& nw = *self.inputs[1];
    if (nx.requires_grad) {
      nx.accumulate_product(self.grad, Op::kNone, nw.value, Op::kNone);
      count_gemm_flops(nx.value.rows(), nw.value.rows(), nw.value.cols());
    }
    if (nw.requires_grad) {
      nw.accumulate_product(self.grad, Op::kTranspose, nx.value, Op::kNone);
      count_gemm_flops(nw.value.rows(), nx.value.rows(), nw.value.cols());
    }
    if (has_bias && self.inputs[2]->requires_grad)
      self.inputs[2]->accumulate(self.grad.colwise().sum());
  });
}

#define NERP_INSTANTIATE(T)                                \
  template Var<T> matmul<T>(const Var<T>&, const Var<T>&); \
  template Var<T> linear<T>(const Var<T>&, const Var<T>&, const Var<T>&);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::ag
