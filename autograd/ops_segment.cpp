// Max and mean over index lists: the k-GNN's aggregation. A forward is a gather plus a row max;
// the argmax of every output element is kept so the backward is a scatter, not a search.
#include <algorithm>
#include <limits>

#include "autograd/ops.h"

namespace nerp::ag {
namespace {

// out (S, M) and argmax (S, M) of x over lists given by an accessor (begin, end of list s).
template <typename T, typename ListFn>
Var<T> max_over_lists(const char* name, const Var<T>& x, std::int32_t num_lists, ListFn list) {
  const Index m = x.cols();
  const MatT<T>& xv = x.value();
  MatT<T> out(num_lists, m);
  // Inference (nothing recorded: the planner's and the collision net's forward passes) needs no
  // argmax, and without it the row max is a branch-free select the compiler vectorises; the
  // values are the same ('>' picks the same element).
  if (!(grad_enabled() && x.requires_grad())) {
#pragma omp parallel for schedule(static) if (static_cast <Index>(num_lists) * m > (1 << 15))
    for (std::int32_t s = 0; s < num_lists; ++s) {
      const auto [begin, end] = list(s);
      T* o = out.row(s).data();
      if (begin == end) {
        std::fill(o, o + m, T(0));
        continue;
      }
      std::copy_n(xv.row(*begin).data(), m, o);
      for (auto it = begin + 1; it != end; ++it) {
        const T* xr = xv.row(*it).data();
        for (Index c = 0; c < m; ++c) o[c] = xr[c] > o[c] ? xr[c] : o[c];
      }
    }
    return Var<T>(std::move(out));
  }
  auto argmax = std::make_shared<MatT<std::int32_t>>(num_lists, m);
  // Lists are independent: split them over the cores when there is enough work.
#pragma omp parallel for schedule(static) if (static_cast <Index>(num_lists) * m > (1 << 15))
  for (std::int32_t s = 0; s < num_lists; ++s) {
    const auto [begin, end] = list(s);
    auto orow = out.row(s);
    auto arow = argmax->row(s);
    if (begin == end) {
      // An empty neighbourhood (a 1-object graph, a lone 2-set) aggregates to 0, as PyG does.
      orow.setZero();
      arow.setConstant(-1);
      continue;
    }
    orow = xv.row(*begin);
    arow.setConstant(*begin);
    for (auto it = begin + 1; it != end; ++it) {
      const std::int32_t i = *it;
      const T* xr = xv.row(i).data();
      for (Index c = 0; c < m; ++c) {
        // Strict '>' keeps the first maximum in list order: ties send the whole gradient to it.
        if (xr[c] > orow[c]) {
          orow[c] = xr[c];
          arow[c] = i;
        }
      }
    }
  }
  (void)name;
  return make_op<T>(std::move(out), {x}, [argmax](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    MatT<T> g = MatT<T>::Zero(nx.value.rows(), nx.value.cols());
    const Index m = g.cols();
    for (Index s = 0; s < argmax->rows(); ++s) {
      const std::int32_t* a = argmax->row(s).data();
      const T* d = self.grad.row(s).data();
      for (Index c = 0; c < m; ++c)
        if (a[c] >= 0) g(a[c], c) += d[c];
    }
    nx.accumulate(g);
  });
}

}  // namespace

template <typename T>
Var<T> segment_max(const Var<T>& x, const IndexLists& lists) {
  lists.check(x.rows(), "segment_max over " + shape_str(x.value()));
  const std::int32_t* items = lists.items.data();
  return max_over_lists<T>("segment_max", x, lists.num_lists(), [&](std::int32_t s) {
    return std::pair{items + lists.offsets[s], items + lists.offsets[s + 1]};
  });
}

template <typename T>
Var<T> neighbour_max(const Var<T>& x, const std::vector<std::int32_t>& table, int degree) {
  NERP_CHECK_SHAPE(degree >= 0 && (degree == 0 || table.size() % degree == 0),
                   "neighbour_max: table of " + std::to_string(table.size()) +
                       " entries is not a multiple of degree " + std::to_string(degree));
  for (auto i : table)
    NERP_CHECK_SHAPE(i >= 0 && i < x.rows(), "neighbour_max: index " + std::to_string(i) +
                                                 " out of range for " + shape_str(x.value()));
  const std::int32_t rows =
      degree == 0 ? 0 : static_cast<std::int32_t>(table.size() / static_cast<std::size_t>(degree));
  const std::int32_t* t = table.data();
  return max_over_lists<T>("neighbour_max", x, rows, [&](std::int32_t s) {
    return std::pair{t + s * degree, t + (s + 1) * degree};
  });
}

template <typename T>
Var<T> segment_mean(const Var<T>& x, const IndexLists& lists) {
  lists.check(x.rows(), "segment_mean over " + shape_str(x.value()));
  return make_op<T>(mean_rows(x.value(), lists), {x}, [lists](Node<T>& self) {
    Node<T>& nx = *self.inputs[0];
    nx.accumulate(spread_mean(self.grad, lists, nx.value.rows()));
  });
}

#define NERP_INSTANTIATE(T)                                          \
  template Var<T> segment_max<T>(const Var<T>&, const IndexLists&);  \
  template Var<T> segment_mean<T>(const Var<T>&, const IndexLists&); \
  template Var<T> neighbour_max<T>(const Var<T>&, const std::vector<std::int32_t>&, int);
NERP_INSTANTIATE(float)
NERP_INSTANTIATE(double)

}  // namespace nerp::ag
