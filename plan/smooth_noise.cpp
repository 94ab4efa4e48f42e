#include "plan/smooth_noise.h"

#include <cholmod.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace nerp::plan {
namespace {

// The dense covariance is (T, T); beyond this it would cost more memory than any horizon needs.
constexpr int kMaxHorizon = 4096;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// (T, 3) upper band of P = A^T A + reg I: band(i, j) = P(i, i + j).
MatD precision_band(int T, double reg, NoiseBoundary boundary) {
  MatD band = MatD::Zero(T, 3);
  // Row r of A has [1, -2, 1] on columns r, r+1, r+2. kFree keeps the rows that lie inside
  // the horizon; kZero starts two rows early and ends two late (the zero padding), dropping
  // the columns outside [0, T).
  const int first = boundary == NoiseBoundary::kFree ? 0 : -2;
  const int last = boundary == NoiseBoundary::kFree ? T - 3 : T - 1;
  const double coef[3] = {1, -2, 1};
  for (int r = first; r <= last; ++r)
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        const int i = r + a, j = r + b;
        if (i < 0 || j >= T) continue;
        band(i, j - i) += coef[a] * coef[b];
      }
  band.col(0).array() += reg;
  return band;
}

}  // namespace

std::string to_string(NoiseBoundary b) {
  return b == NoiseBoundary::kFree ? "free" : "zero";
}

NoiseBoundary parse_noise_boundary(const std::string& text) {
  if (text == "free") return NoiseBoundary::kFree;
  if (text == "zero") return NoiseBoundary::kZero;
  throw Error("noise boundary: expected 'free' or 'zero', got '" + text + "'");
}

// Owns CHOLMOD's state. The common lives on the heap (inside Impl) so that moving a SmoothNoise
// never moves the struct the factor was made with.
struct SmoothNoise::Impl {
  cholmod_common cc;
  cholmod_factor* factor = nullptr;

  Impl() {
    cholmod_start(&cc);
    cc.print = 0;  // errors become nerp::Error below, not text on stderr
    // P is already banded: the natural ordering has no fill-in, and keeps L's rows in time order.
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_NATURAL;
    cc.postorder = false;
    cc.supernodal = CHOLMOD_SIMPLICIAL;
    cc.final_ll = true;  // L L^T, not L D L^T: sampling solves with L^T alone
  }
  ~Impl() {
    if (factor) cholmod_free_factor(&factor, &cc);
    cholmod_finish(&cc);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // RAII for the dense matrices cholmod_solve allocates.
  struct DenseDeleter {
    cholmod_common* cc;
    void operator()(cholmod_dense* d) const { cholmod_free_dense(&d, cc); }
  };
  using Dense = std::unique_ptr<cholmod_dense, DenseDeleter>;

  Dense dense(int rows, int cols) {
    cholmod_dense* d = cholmod_allocate_dense(rows, cols, rows, CHOLMOD_REAL, &cc);
    NERP_CHECK(d, "SmoothNoise: CHOLMOD could not allocate a " + std::to_string(rows) + " x " +
                      std::to_string(cols) + " matrix");
    return Dense(d, DenseDeleter{&cc});
  }
  // x = op(L)^{-1} b, op one of CHOLMOD_Lt, CHOLMOD_A, ...
  Dense solve(int op, const cholmod_dense* b) {
    cholmod_dense* x = cholmod_solve(op, factor, const_cast<cholmod_dense*>(b), &cc);
    NERP_CHECK(x, "SmoothNoise: CHOLMOD solve failed (status " + std::to_string(cc.status) + ")");
    return Dense(x, DenseDeleter{&cc});
  }
};

SmoothNoise::SmoothNoise(int horizon, double reg, NoiseBoundary boundary)
    : horizon_(horizon), reg_(reg), boundary_(boundary) {
  NERP_CHECK(horizon >= 1 && horizon <= kMaxHorizon, "SmoothNoise: horizon must be in [1, " +
                                                         std::to_string(kMaxHorizon) + "], got " +
                                                         std::to_string(horizon));
  NERP_CHECK(std::isfinite(reg), "SmoothNoise: reg must be finite, got " + num(reg));
  if (boundary == NoiseBoundary::kFree)
    NERP_CHECK(reg > 0,
               "SmoothNoise: reg must be > 0 with the free boundary (constants and "
               "ramps have no acceleration), got " +
                   num(reg));
  else
    NERP_CHECK(reg >= 0, "SmoothNoise: reg must be >= 0, got " + num(reg));

  impl_ = std::make_unique<Impl>();
  cholmod_common* cc = &impl_->cc;
  const int T = horizon;
  const MatD band = precision_band(T, reg, boundary);

  // The upper triangle as triplets (stype 1: CHOLMOD reads P as symmetric from it).
  cholmod_triplet* trip = cholmod_allocate_triplet(T, T, 3 * T, 1, CHOLMOD_REAL, cc);
  NERP_CHECK(trip, "SmoothNoise: CHOLMOD could not allocate the precision matrix");
  auto* ti = static_cast<int*>(trip->i);
  auto* tj = static_cast<int*>(trip->j);
  auto* tx = static_cast<double*>(trip->x);
  std::size_t n = 0;
  for (int i = 0; i < T; ++i)
    for (int k = 0; k < 3 && i + k < T; ++k) {
      if (band(i, k) == 0) continue;
      ti[n] = i;
      tj[n] = i + k;
      tx[n] = band(i, k);
      ++n;
    }
  trip->nnz = n;
  cholmod_sparse* P = cholmod_triplet_to_sparse(trip, n, cc);
  cholmod_free_triplet(&trip, cc);
  NERP_CHECK(P, "SmoothNoise: CHOLMOD could not build the sparse precision matrix");

  impl_->factor = cholmod_analyze(P, cc);
  const bool ok = impl_->factor && cholmod_factorize(P, impl_->factor, cc);
  cholmod_free_sparse(&P, cc);
  NERP_CHECK(ok && cc->status == CHOLMOD_OK && impl_->factor->minor == static_cast<size_t>(T),
             "SmoothNoise: the precision matrix (T " + std::to_string(T) + ", reg " + num(reg) +
                 ") is not positive definite");
  NERP_CHECK(impl_->factor->is_ll && impl_->factor->ordering == CHOLMOD_NATURAL,
             "SmoothNoise: CHOLMOD did not give a naturally ordered L L^T factor");

  // P^{-1} column by column, for the normalisation and for covariance().
  Impl::Dense eye = impl_->dense(T, T);
  auto* e = static_cast<double*>(eye->x);
  for (int j = 0; j < T; ++j)
    for (int i = 0; i < T; ++i) e[static_cast<std::size_t>(j) * T + i] = i == j ? 1 : 0;
  Impl::Dense inv = impl_->solve(CHOLMOD_A, eye.get());
  const auto* v = static_cast<const double*>(inv->x);
  cov_.resize(T, T);
  for (int j = 0; j < T; ++j)
    for (int i = 0; i < T; ++i) cov_(i, j) = v[static_cast<std::size_t>(j) * T + i];
  const double max_var = cov_.diagonal().maxCoeff();
  cov_ /= max_var;
  scale_ = 1 / std::sqrt(max_var);
}

SmoothNoise::~SmoothNoise() = default;
SmoothNoise::SmoothNoise(SmoothNoise&&) noexcept = default;
SmoothNoise& SmoothNoise::operator=(SmoothNoise&&) noexcept = default;

MatD SmoothNoise::sample(int count, int dims, Rng& rng) const {
  NERP_CHECK(count >= 0, "SmoothNoise::sample: count must be >= 0, got " + std::to_string(count));
  NERP_CHECK(dims >= 1, "SmoothNoise::sample: dims must be >= 1, got " + std::to_string(dims));
  NERP_CHECK(impl_, "SmoothNoise::sample: use of a moved-from SmoothNoise");
  const int T = horizon_;
  MatD out(static_cast<Index>(count) * T, dims);
  if (count == 0) return out;
  // One CHOLMOD column per (sample, dim): column c = k * dims + d holds z over the horizon.
  const int cols = count * dims;
  Impl::Dense z = impl_->dense(T, cols);
  auto* zx = static_cast<double*>(z->x);
  const std::size_t total = static_cast<std::size_t>(T) * cols;
  for (std::size_t i = 0; i < total; ++i) zx[i] = rng.normal();
  Impl::Dense x = impl_->solve(CHOLMOD_Lt, z.get());
  const auto* xx = static_cast<const double*>(x->x);
  for (int k = 0; k < count; ++k)
    for (int d = 0; d < dims; ++d) {
      const double* col = xx + static_cast<std::size_t>(k * dims + d) * T;
      for (int t = 0; t < T; ++t) out(static_cast<Index>(k) * T + t, d) = col[t] * scale_;
    }
  return out;
}

MatD SmoothNoise::sample(int count, const Eigen::VectorXd& std, Rng& rng) const {
  NERP_CHECK(std.size() >= 1, "SmoothNoise::sample: std must have at least one entry");
  for (Index d = 0; d < std.size(); ++d)
    NERP_CHECK(std::isfinite(std(d)) && std(d) >= 0,
               "SmoothNoise::sample: std[" + std::to_string(d) + "] must be finite and >= 0, got " +
                   num(std(d)));
  MatD out = sample(count, static_cast<int>(std.size()), rng);
  out *= std.asDiagonal();
  return out;
}

MatD SmoothNoise::precision() const {
  const int T = horizon_;
  const MatD band = precision_band(T, reg_, boundary_);
  MatD P = MatD::Zero(T, T);
  for (int i = 0; i < T; ++i)
    for (int k = 0; k < 3 && i + k < T; ++k) P(i, i + k) = P(i + k, i) = band(i, k);
  return P;
}

}  // namespace nerp::plan
