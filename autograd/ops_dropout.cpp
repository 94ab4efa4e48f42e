// Inverted dropout. The mask comes from the caller's stream, so training curves are reproducible
// and each planning replica (one row each) gets its own mask.
#include <cmath>

#include "autograd/ops.h"

namespace nerp::ag {

template <typename T>
Var<T> dropout(const Var<T>& x, double p, bool training, Rng& rng) {
  NERP_CHECK(p >= 0.0 && p < 1.0, "dropout: p must be in [0, 1), got " + std::to_string(p));
  if (!training || p == 0.0) return x;
  const T keep_scale = T(1) / static_cast<T>(1.0 - p);
  // uniform() < p  <=>  (u >> 11) < p * 2^53 (exact: both sides are scaled by a power of two),
  // so the draws and the mask are those of Rng::uniform without the conversion.
  const auto cut = static_cast<std::uint64_t>(std::ceil(p * 0x1.0p53));
  const bool recording = grad_enabled() && x.requires_grad();
  if (!recording) {
    // Inference (the planner's dropout proposals): the same draws and products, no mask kept.
    MatT<T> out(x.rows(), x.cols());
    const T* in = x.value().data();
    T* o = out.data();
    for (Index k = 0; k < out.size(); ++k)
      o[k] = in[k] * ((rng.next_u64() >> 11) < cut ? T(0) : keep_scale);
    return Var<T>(std::move(out));
  }
  auto mask = std::make_shared<MatT<T>>(x.rows(), x.cols());
  T* m = mask->data();
  for (Index k = 0; k < mask->size(); ++k) m[k] = (rng.next_u64() >> 11) < cut ? T(0) : keep_scale;
  MatT<T> out = x.value().cwiseProduct(*mask);
  return make_op<T>(std::move(out), {x}, [mask](Node<T>& self) {
    self.inputs[0]->accumulate(self.grad.cwiseProduct(*mask));
  });
}

template Var<float> dropout<float>(const Var<float>&, double, bool, Rng&);
template Var<double> dropout<double>(const Var<double>&, double, bool, Rng&);

}  // namespace nerp::ag
