// Inverted dropout. The mask comes from the caller's stream, so training curves are reproducible
// and each planning replica (one row each) gets its own mask.
#include <cmath>

#include "autograd/ops.h"

namespace nerp::ag {

template <typename T>
Var<T> dropout(const Var<T>& x, double p, bool training, Rng& rng, RowShare share) {
  NERP_CHECK(p >= 0.0 && p < 1.0, "dropout: p must be in [0, 1), got " + std::to_string(p));
  if (!training || p == 0.0) return x;
  const T keep_scale = T(1) / static_cast<T>(1.0 - p);
  // uniform() < p  <=>  (u >> 11) < p * 2^53 (exact: both sides are scaled by a power of two),
  // so the draws and the mask are those of Rng::uniform without the conversion.
  const auto cut = static_cast<std::uint64_t>(std::ceil(p * 0x1.0p53));
  // The masks are drawn row-major (MatT is row-major), so the rows of the other shares are whole
  // runs of the stream, drawn and dropped before and after x's own.
  const auto skip = [&rng, cols = x.cols()](Index rows) {
    for (Index k = 0; k < rows * cols; ++k) (void)rng.next_u64();
  };
  skip(share.before);
  Var<T> out;
  if (!(grad_enabled() && x.requires_grad())) {
    // Inference (the planner's dropout proposals): the same draws and products, no mask kept.
    MatT<T> y(x.rows(), x.cols());
    const T* in = x.value().data();
    T* o = y.data();
    for (Index k = 0; k < y.size(); ++k)
      o[k] = in[k] * ((rng.next_u64() >> 11) < cut ? T(0) : keep_scale);
    out = Var<T>(std::move(y));
  } else {
    auto mask = std::make_shared<MatT<T>>(x.rows(), x.cols());
    T* m = mask->data();
    for (Index k = 0; k < mask->size(); ++k)
      m[k] = (rng.next_u64() >> 11) < cut ? T(0) : keep_scale;
    MatT<T> y = x.value().cwiseProduct(*mask);
    out = make_op<T>(std::move(y), {x}, [mask](Node<T>& self) {
      self.inputs[0]->accumulate(self.grad.cwiseProduct(*mask));
    });
  }
  skip(share.after);
  return out;
}

template Var<float> dropout<float>(const Var<float>&, double, bool, Rng&, RowShare);
template Var<double> dropout<double>(const Var<double>&, double, bool, Rng&, RowShare);

}  // namespace nerp::ag
