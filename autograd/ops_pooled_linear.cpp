// pooled_linear: a Linear layer applied to mean-pooled rows plus a constant last input column,
// computed without materialising the pooled input.
//
// The k-GNN's first convolution on k-sets sees x_s = [mean_{i∈s} h_i, 1]. Because the mean is
// linear, W x_s + b = mean_{i∈s} (W[:, :H] h_i) + W[:, H] + b: one GEMM over the n nodes instead
// of one over the C(n, k) sets (2x fewer FLOPs at 5 objects, 7x fewer for triples at 8).
#include "autograd/ops.h"

namespace nerp::ag {

template <typename T>
Var<T> pooled_linear(const Var<T>& h, const Var<T>& w, const Var<T>& b, const IndexLists& sets) {
  const Index in = h.cols();
  NERP_CHECK_SHAPE(w.cols() == in + 1, "pooled_linear: input " + shape_str(h.value()) +
                                           " needs a weight with " + std::to_string(in + 1) +
                                           " cols (features + constant), got " +
                                           shape_str(w.value()));
  const bool has_bias = b.defined();
  if (has_bias)
    NERP_CHECK_SHAPE(b.rows() == 1 && b.cols() == w.rows(),
                     "pooled_linear: bias " + shape_str(b.value()) + " does not match weight " +
                         shape_str(w.value()));
  sets.check(h.rows(), "pooled_linear over " + shape_str(h.value()));
  // y (N, out) = h W[:, :H]ᵀ
  MatT<T> y(h.rows(), w.rows());
  gemm<T>(h.value(), Op::kNone, w.value().leftCols(in), Op::kTranspose, y);
  count_gemm_flops(h.rows(), in, w.rows());
  RowVecT<T> constant = w.value().col(in).transpose();
  if (has_bias) constant += b.value().row(0);
  MatT<T> out = mean_rows(y, sets);
  out.rowwise() += constant;
  std::vector<Var<T>> inputs{h, w};
  if (has_bias) inputs.push_back(b);
  return make_op<T>(std::move(out), std::move(inputs), [sets, has_bias](Node<T>& self) {
    Node<T>& nh = *self.inputs[0];
    Node<T>& nw = *self.inputs[1];
    const Index in = nh.value.cols();
    // dy (N, out): each set's gradient shared equally by its members.
    const MatT<T> dy = spread_mean(self.grad, sets, nh.value.rows());
    if (nh.requires_grad) {
      nh.accumulate_product(dy, Op::kNone, nw.value.leftCols(in), Op::kNone);
      count_gemm_flops(dy.rows(), dy.cols(), in);
    }
    if (nw.requires_grad) {
      MatT<T> dw(nw.value.rows(), in + 1);
      gemm<T>(dy, Op::kTranspose, nh.value, Op::kNone, dw.leftCols(in));
      count_gemm_flops(dy.cols(), dy.rows(), in);
      dw.col(in) = self.grad.colwise().sum().transpose();
      nw.accumulate(dw);
    }
    if (has_bias && self.inputs[2]->requires_grad)
      self.inputs[2]->accumulate(self.grad.colwise().sum());
  });
}

template Var<float> pooled_linear<float>(const Var<float>&, const Var<float>&, const Var<float>&,
                                         const IndexLists&);
template Var<double> pooled_linear<double>(const Var<double>&, const Var<double>&,
                                           const Var<double>&, const IndexLists&);

}  // namespace nerp::ag
