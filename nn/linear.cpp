#include "nn/linear.h"

#include <cmath>

namespace nerp::nn {

template <typename T>
Linear<T>::Linear(int in, int out, bool with_bias, Rng& rng) {
  NERP_CHECK(in > 0 && out > 0, "Linear: sizes must be positive, got in " + std::to_string(in) +
                                    " out " + std::to_string(out));
  // kaiming_uniform_(a = sqrt(5)) reduces to this bound; PyTorch uses the same for the bias.
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  auto draw = [&](Index r, Index c) {
    MatT<T> m(r, c);
    for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<T>(rng.uniform(-bound, bound));
    return m;
  };
  weight = ag::Var<T>(draw(out, in), true);
  this->register_parameter("weight", weight, {out, in});
  if (with_bias) {
    bias = ag::Var<T>(draw(1, out), true);
    this->register_parameter("bias", bias, {out});
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace nerp::nn
