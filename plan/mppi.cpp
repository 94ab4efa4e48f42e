#include "plan/mppi.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/error.h"

namespace nerp::plan {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string key_of(const Config& s, const std::string& key) {
  return where(s.file(), s.path().empty() ? key : s.path() + "." + key);
}

// Ranges shared by from_config and validate().
constexpr int kMaxSamples = 65536;
constexpr int kMaxHorizon = 1000;
constexpr int kMaxIterations = 100;
constexpr double kMinDt = 1e-6, kMaxDt = 10;
constexpr double kMinLambda = 1e-12;
constexpr double kMaxStd = 1e3;
constexpr double kMaxMargin = 10;
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// Validates before any member is built from them (the noise's constructor would otherwise
// throw first, with a message that does not name the MPPI field).
MppiParams Mppi::checked(const MppiParams& params, const JointLimits& limits) {
  limits.validate();
  params.validate(limits.dims());
  return params;
}

MppiParams MppiParams::from_config(const Config& s, int dims) {
  MppiParams p;
  p.samples = s.get_int("samples", p.samples, 2, kMaxSamples);
  p.horizon = s.get_int("horizon", p.horizon, 1, kMaxHorizon);
  p.dt = s.get_double("dt", p.dt, kMinDt, kMaxDt);
  p.lambda = s.get_double("lambda", p.lambda, kMinLambda, kInf);
  p.lambda_mode = s.get_string("lambda_mode", "absolute", {"absolute", "relative"}) == "absolute"
                      ? LambdaMode::kAbsolute
                      : LambdaMode::kRelative;
  p.iterations = s.get_int("iterations", p.iterations, 1, kMaxIterations);
  p.noise_std = s.get_double_list("noise_std", p.noise_std, 0, kMaxStd);
  if (p.noise_std.size() != 1 && static_cast<int>(p.noise_std.size()) != dims)
    throw Error(key_of(s, "noise_std") + ": expected 1 value or " + std::to_string(dims) +
                " (one per joint), got " + std::to_string(p.noise_std.size()));
  p.noise_boundary = parse_noise_boundary(s.get_string("noise_boundary", "free", {"free", "zero"}));
  p.noise_reg = s.get_double("noise_reg", p.noise_reg, 0, 1e6);
  if (p.noise_boundary == NoiseBoundary::kFree && !(p.noise_reg > 0))
    throw Error(key_of(s, "noise_reg") + ": expected a value > 0 with noise_boundary free, got " +
                num(p.noise_reg));
  p.smoothness_weight = s.get_double("smoothness_weight", p.smoothness_weight, 0, kInf);
  p.control_weight = s.get_double("control_weight", p.control_weight, 0, kInf);
  p.limit_weight = s.get_double("limit_weight", p.limit_weight, 0, kInf);
  p.limit_margin = s.get_double("limit_margin", p.limit_margin, 0, kMaxMargin);
  p.shift_fill = s.get_string("shift_fill", "zero", {"zero", "repeat"}) == "zero"
                     ? ShiftFill::kZero
                     : ShiftFill::kRepeat;
  return p;
}

void MppiParams::validate(int dims) const {
  auto check_int = [](const char* name, int v, int lo, int hi) {
    NERP_CHECK(v >= lo && v <= hi, std::string("mppi: ") + name + " must be in [" +
                                       std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                       std::to_string(v));
  };
  // !(v >= lo) rather than v < lo: NaN fails too.
  auto check_double = [](const char* name, double v, double lo, double hi) {
    NERP_CHECK(v >= lo && v <= hi && !std::isnan(v), std::string("mppi: ") + name +
                                                         " must be in [" + num(lo) + ", " +
                                                         num(hi) + "], got " + num(v));
  };
  check_int("samples", samples, 2, kMaxSamples);
  check_int("horizon", horizon, 1, kMaxHorizon);
  check_int("iterations", iterations, 1, kMaxIterations);
  check_double("dt", dt, kMinDt, kMaxDt);
  check_double("lambda", lambda, kMinLambda, std::numeric_limits<double>::max());
  NERP_CHECK(noise_std.size() == 1 || static_cast<int>(noise_std.size()) == dims,
             "mppi: noise_std: expected 1 value or " + std::to_string(dims) +
                 " (one per joint), got " + std::to_string(noise_std.size()));
  for (double v : noise_std) check_double("noise_std", v, 0, kMaxStd);
  check_double("noise_reg", noise_reg, noise_boundary == NoiseBoundary::kFree ? 1e-300 : 0, 1e6);
  const double big = std::numeric_limits<double>::max();
  check_double("smoothness_weight", smoothness_weight, 0, big);
  check_double("control_weight", control_weight, 0, big);
  check_double("limit_weight", limit_weight, 0, big);
  check_double("limit_margin", limit_margin, 0, kMaxMargin);
}

std::string MppiParams::summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "K %d, T %d, dt %.3g s, lambda %.3g (%s), iterations %d, noise %s reg %.3g, "
                "weights smooth %.3g control %.3g limit %.3g (margin %.3g)",
                samples, horizon, dt, lambda,
                lambda_mode == LambdaMode::kAbsolute ? "absolute" : "relative", iterations,
                to_string(noise_boundary).c_str(), noise_reg, smoothness_weight, control_weight,
                limit_weight, limit_margin);
  return buf;
}

void JointLimits::validate() const {
  const Index D = lower.size();
  NERP_CHECK(D >= 1, "joint limits: need at least one joint");
  NERP_CHECK(upper.size() == D && velocity.size() == D,
             "joint limits: lower has " + std::to_string(D) + " joints, upper " +
                 std::to_string(upper.size()) + ", velocity " + std::to_string(velocity.size()));
  for (Index j = 0; j < D; ++j) {
    const std::string name = "joint limits: joint " + std::to_string(j) + ": ";
    NERP_CHECK(
        std::isfinite(lower(j)) && std::isfinite(upper(j)) && lower(j) < upper(j),
        name + "expected finite lower < upper, got [" + num(lower(j)) + ", " + num(upper(j)) + "]");
    NERP_CHECK(std::isfinite(velocity(j)) && velocity(j) > 0,
               name + "expected a finite velocity limit > 0, got " + num(velocity(j)));
  }
}

Mppi::Mppi(const MppiParams& params, const JointLimits& limits, MppiCost& cost)
    : params_(checked(params, limits)),
      limits_(limits),
      cost_(&cost),
      noise_(params.horizon, params.noise_reg, params.noise_boundary) {
  const int D = limits_.dims();
  noise_std_.resize(D);
  for (int j = 0; j < D; ++j)
    noise_std_(j) = params_.noise_std.size() == 1 ? params_.noise_std[0] : params_.noise_std[j];
  const int K = params_.samples, T = params_.horizon;
  batch_.samples = K;
  batch_.horizon = T;
  batch_.states.resize(static_cast<Index>(K) * (T + 1), D);
  batch_.controls.resize(static_cast<Index>(K) * T, D);
  reset();
}

void Mppi::reset() {
  nominal_ = MatD::Zero(params_.horizon, dims());
  last_u_ = Eigen::VectorXd::Zero(dims());
  stats_ = MppiStats{};
}

Eigen::VectorXd Mppi::clamp_state(const Eigen::VectorXd& q) const {
  return q.cwiseMax(limits_.lower).cwiseMin(limits_.upper);
}

Eigen::VectorXd Mppi::step(const Eigen::VectorXd& q, Rng& rng) {
  optimise(q, rng);
  return shift(q);
}

void Mppi::optimise(const Eigen::VectorXd& q, Rng& rng) {
  NERP_CHECK(q.size() == dims(), "mppi: state has " + std::to_string(q.size()) +
                                     " joints, expected " + std::to_string(dims()));
  NERP_CHECK(q.allFinite(), "mppi: state is not finite");
  const Clock::time_point t0 = Clock::now();
  stats_.cost_seconds = 0;
  const Eigen::VectorXd q0 = clamp_state(q);
  for (int i = 0; i < params_.iterations; ++i) iterate(q0, rng);
  stats_.seconds = seconds_since(t0);
}

void Mppi::iterate(const Eigen::VectorXd& q0, Rng& rng) {
  const int K = params_.samples, T = params_.horizon;
  const double dt = params_.dt;
  // (K-1)*T, D): sample 0 is the nominal without noise.
  const MatD eps = noise_.sample(K - 1, noise_std_, rng);
  const Eigen::RowVectorXd lo = limits_.lower.transpose(), hi = limits_.upper.transpose();
  const Eigen::RowVectorXd vmax = limits_.velocity.transpose();
  MatD& states = batch_.states;
  MatD& controls = batch_.controls;
  Eigen::RowVectorXd q(dims()), u(dims()), next(dims());
  for (int k = 0; k < K; ++k) {
    q = q0.transpose();
    states.row(static_cast<Index>(k) * (T + 1)) = q;
    for (int t = 0; t < T; ++t) {
      u = nominal_.row(t);
      if (k > 0) u += eps.row(static_cast<Index>(k - 1) * T + t);
      u = u.cwiseMax(-vmax).cwiseMin(vmax);
      next = (q + u * dt).cwiseMax(lo).cwiseMin(hi);
      // The applied control: what the joint box let through (a joint at its limit stands still).
      controls.row(static_cast<Index>(k) * T + t) = (next - q) / dt;
      states.row(static_cast<Index>(k) * (T + 1) + t + 1) = next;
      q = next;
    }
  }

  const Clock::time_point tc = Clock::now();
  const Eigen::VectorXd user = cost_->evaluate(batch_);
  stats_.cost_seconds += seconds_since(tc);
  NERP_CHECK(user.size() == K, "mppi: the cost returned " + std::to_string(user.size()) +
                                   " values, expected one per rollout (" + std::to_string(K) + ")");
  const Eigen::VectorXd S = user + builtin_costs();
  for (int k = 0; k < K; ++k)
    NERP_CHECK(!std::isnan(S(k)), "mppi: the cost of rollout " + std::to_string(k) + " is NaN");

  const double best = S.minCoeff();
  stats_.min_cost = best;
  stats_.nominal_cost = S(0);
  std::vector<double> finite;
  finite.reserve(K);
  for (int k = 0; k < K; ++k)
    if (std::isfinite(S(k))) finite.push_back(S(k));
  const int n = static_cast<int>(finite.size());
  stats_.infeasible = K - n;
  double sum = 0;
  for (double v : finite) sum += v;
  stats_.mean_cost = n > 0 ? sum / n : kInf;
  if (n == 0) {  // nothing to learn from: keep the nominal
    stats_.ess = 0;
    stats_.lambda = params_.lambda;
    return;
  }
  double lambda = params_.lambda;
  if (params_.lambda_mode == LambdaMode::kRelative) {
    // The median, not the mean: one rollout through an obstacle's huge penalty would otherwise
    // flatten the weights of all the others.
    std::nth_element(finite.begin(), finite.begin() + n / 2, finite.end());
    const double spread = finite[n / 2] - best;
    lambda = spread > 0 ? lambda * spread : kInf;  // all equal: equal weights
  }
  stats_.lambda = lambda;
  // exp(-(S - min) / lambda): the best rollout weighs 1 before normalising, so no underflow of
  // every weight at once; infinite costs weigh exactly 0.
  Eigen::VectorXd w(K);
  for (int k = 0; k < K; ++k) w(k) = std::isfinite(S(k)) ? std::exp(-(S(k) - best) / lambda) : 0;
  w /= w.sum();
  stats_.ess = 1 / w.squaredNorm();
  // The weighted mean of the applied sequences (equal to u + sum_k w_k eps_k, with the noise
  // as clamped): inside the limits, see the header.
  nominal_.setZero();
  for (int k = 0; k < K; ++k)
    if (w(k) > 0) nominal_ += w(k) * controls.middleRows(static_cast<Index>(k) * T, T);
}

Eigen::VectorXd Mppi::builtin_costs() const {
  const int K = params_.samples, T = params_.horizon, D = dims();
  const MatD& controls = batch_.controls;
  const MatD& states = batch_.states;
  const double margin = params_.limit_margin;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(K);
  for (int k = 0; k < K; ++k) {
    const auto u = controls.middleRows(static_cast<Index>(k) * T, T);  // (T, D)
    double smooth = (u.row(0) - last_u_.transpose()).squaredNorm();
    if (T > 1) smooth += (u.bottomRows(T - 1) - u.topRows(T - 1)).squaredNorm();
    double limit = 0;
    if (margin > 0 && params_.limit_weight > 0)
      for (int t = 1; t <= T; ++t)
        for (int j = 0; j < D; ++j) {
          const double q = states(static_cast<Index>(k) * (T + 1) + t, j);
          const double d = std::min(q - limits_.lower(j), limits_.upper(j) - q);
          if (d < margin) limit += (1 - d / margin) * (1 - d / margin);
        }
    c(k) = params_.smoothness_weight * smooth + params_.control_weight * u.squaredNorm() +
           params_.limit_weight * limit;
  }
  return c;
}

Eigen::VectorXd Mppi::shift(const Eigen::VectorXd& q) {
  NERP_CHECK(q.size() == dims(), "mppi: state has " + std::to_string(q.size()) +
                                     " joints, expected " + std::to_string(dims()));
  NERP_CHECK(q.allFinite(), "mppi: state is not finite");
  const Eigen::VectorXd& v = limits_.velocity;
  const double dt = params_.dt;
  Eigen::VectorXd u = nominal_.row(0).transpose().cwiseMax(-v).cwiseMin(v);
  // Relative to q as given: a q slightly outside the box is moved back into it, at most at
  // the velocity limit.
  u = ((clamp_state(q + u * dt) - q) / dt).cwiseMax(-v).cwiseMin(v);
  const int T = params_.horizon;
  for (int t = 0; t + 1 < T; ++t) nominal_.row(t) = nominal_.row(t + 1);
  if (params_.shift_fill == ShiftFill::kZero) nominal_.row(T - 1).setZero();
  // kRepeat: the last row still holds the old last control.
  last_u_ = u;
  return u;
}

MatD Mppi::nominal_states(const Eigen::VectorXd& q) const {
  NERP_CHECK(q.size() == dims(), "mppi: state has " + std::to_string(q.size()) +
                                     " joints, expected " + std::to_string(dims()));
  const int T = params_.horizon;
  MatD out(T + 1, dims());
  Eigen::VectorXd x = clamp_state(q);
  out.row(0) = x.transpose();
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd u =
        nominal_.row(t).transpose().cwiseMax(-limits_.velocity).cwiseMin(limits_.velocity);
    x = clamp_state(x + u * params_.dt);
    out.row(t + 1) = x.transpose();
  }
  return out;
}

}  // namespace nerp::plan
