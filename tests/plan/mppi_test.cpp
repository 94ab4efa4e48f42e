// plan/smooth_noise and plan/mppi: the noise has the covariance it claims and is smooth; MPPI
// reaches goals, goes around an obstacle, and never leaves the joint or velocity limits.
#include "plan/mppi.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "plan/smooth_noise.h"
#include "support/test_util.h"

namespace nerp::plan {
namespace {

// The test's own A (rows x T), written from the definition: rows of [1, -2, 1] over the
// sequence, padded with two zeros on each side for kZero, interior rows only for kFree.
MatD second_difference(int T, NoiseBoundary b) {
  const int pad = b == NoiseBoundary::kZero ? 2 : 0;
  const int n = T + 2 * pad;  // padded length
  const int rows = std::max(n - 2, 0);
  MatD A = MatD::Zero(rows, T);
  for (int r = 0; r < rows; ++r)
    for (int a = 0; a < 3; ++a) {
      const int col = r + a - pad;
      if (col >= 0 && col < T) A(r, col) = a == 1 ? -2 : 1;
    }
  return A;
}

MatD expected_covariance(int T, double reg, NoiseBoundary b) {
  const MatD A = second_difference(T, b);
  const MatD P = A.transpose() * A + reg * MatD::Identity(T, T);
  MatD inv = P.llt().solve(MatD::Identity(T, T));
  return inv / inv.diagonal().maxCoeff();
}

// (T, T) E[x x^T] over every (sample, dim) column of X (count*T, dims).
MatD second_moment(const MatD& X, int T) {
  const Index n = X.rows() / T * X.cols();
  MatD C = MatD::Zero(T, T);
  for (Index k = 0; k < X.rows() / T; ++k)
    for (Index d = 0; d < X.cols(); ++d) {
      const Eigen::VectorXd x = X.block(k * T, d, T, 1);
      C += x * x.transpose();
    }
  return C / static_cast<double>(n);
}

// Mean squared second difference per column of X (count*T, dims).
double mean_sq_second_difference(const MatD& X, int T) {
  double sum = 0;
  Index n = 0;
  for (Index k = 0; k < X.rows() / T; ++k)
    for (Index d = 0; d < X.cols(); ++d)
      for (int t = 1; t + 1 < T; ++t) {
        const double a = X(k * T + t - 1, d) - 2 * X(k * T + t, d) + X(k * T + t + 1, d);
        sum += a * a;
        ++n;
      }
  return sum / static_cast<double>(n);
}

using test::error_of;

TEST(SmoothNoise, PrecisionAndCovarianceMatchTheDefinition) {
  for (NoiseBoundary b : {NoiseBoundary::kFree, NoiseBoundary::kZero})
    for (int T : {1, 2, 3, 9}) {
      const double reg = 0.05;
      const SmoothNoise noise(T, reg, b);
      const MatD A = second_difference(T, b);
      const MatD P = A.transpose() * A + reg * MatD::Identity(T, T);
      EXPECT_LT((noise.precision() - P).cwiseAbs().maxCoeff(), 1e-12) << to_string(b) << T;
      EXPECT_LT((noise.covariance() - expected_covariance(T, reg, b)).cwiseAbs().maxCoeff(), 1e-9)
          << to_string(b) << " T " << T;
      EXPECT_NEAR(noise.covariance().diagonal().maxCoeff(), 1, 1e-12);
    }
}

// Each entry of the sample second moment over N independent zero-mean Gaussian columns has
// variance (C_ii C_jj + C_ij^2) / N; 5 of those standard deviations, over T(T+1)/2 = 78 entries,
// fail by chance with probability < 78 * 6e-7 (and the seed is fixed).
TEST(SmoothNoise, SampleCovarianceMatchesScaledInversePrecision) {
  const int T = 12;
  for (NoiseBoundary b : {NoiseBoundary::kFree, NoiseBoundary::kZero}) {
    const SmoothNoise noise(T, 0.01, b);
    Rng rng(7);
    const MatD X = noise.sample(5000, 4, rng);  // N = 20000 columns
    ASSERT_EQ(X.rows(), 5000 * T);
    ASSERT_EQ(X.cols(), 4);
    const double N = 20000;
    const MatD C = expected_covariance(T, 0.01, b);
    const MatD S = second_moment(X, T);
    for (int i = 0; i < T; ++i)
      for (int j = i; j < T; ++j) {
        const double sd = std::sqrt((C(i, i) * C(j, j) + C(i, j) * C(i, j)) / N);
        EXPECT_NEAR(S(i, j), C(i, j), 5 * sd) << to_string(b) << " (" << i << ", " << j << ")";
      }
  }
}

TEST(SmoothNoise, PerJointStdScalesTheLargestMarginal) {
  const int T = 10;
  const SmoothNoise noise(T, 0.01);
  Rng rng(3);
  const Eigen::Vector3d std(0.5, 2.0, 0.0);
  const MatD X = noise.sample(20000, std, rng);
  for (int d = 0; d < 3; ++d) {
    double max_var = 0;
    for (int t = 0; t < T; ++t) {
      double v = 0;
      for (int k = 0; k < 20000; ++k) v += X(k * T + t, d) * X(k * T + t, d);
      max_var = std::max(max_var, v / 20000);
    }
    // The variance estimate's relative std is sqrt(2 / N) = 1%: 5% is 5 of them.
    EXPECT_NEAR(std::sqrt(max_var), std(d), 0.025 * std(d) + 1e-15) << "dim " << d;
  }
}

TEST(SmoothNoise, SmootherThanWhiteNoiseOfTheSameMarginalStd) {
  for (NoiseBoundary b : {NoiseBoundary::kFree, NoiseBoundary::kZero}) {
    const int T = 16;
    const SmoothNoise noise(T, 0.01, b);
    Rng rng(11);
    const MatD X = noise.sample(2000, 2, rng);
    // White noise with the smooth noise's mean per-step variance.
    const double sd = std::sqrt(noise.covariance().diagonal().mean());
    MatD W(X.rows(), X.cols());
    for (Index i = 0; i < W.size(); ++i) W.data()[i] = sd * rng.normal();
    const double smooth = mean_sq_second_difference(X, T);
    const double white = mean_sq_second_difference(W, T);
    std::printf("%s: mean squared second difference %.3g, white noise %.3g (ratio %.2g)\n",
                to_string(b).c_str(), smooth, white, smooth / white);
    EXPECT_NEAR(white, 6 * sd * sd, 0.1 * 6 * sd * sd);  // the white-noise reference is right
    EXPECT_LT(smooth, 0.05 * white) << to_string(b);     // measured 0.009 (free), 0.023 (zero)
  }
}

TEST(SmoothNoise, SameSeedSameSamplesOtherSeedOthers) {
  const SmoothNoise noise(8, 0.01);
  Rng a(42), b(42), c(43);
  const MatD xa = noise.sample(10, 3, a), xb = noise.sample(10, 3, b), xc = noise.sample(10, 3, c);
  EXPECT_EQ(xa, xb);
  EXPECT_GT((xa - xc).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_NE(noise.sample(10, 3, a), xa);  // the stream moves on
}

TEST(SmoothNoise, MovedNoiseKeepsItsFactor) {
  SmoothNoise a(8, 0.01);
  Rng r1(5), r2(5);
  const MatD before = a.sample(4, 2, r1);
  SmoothNoise b(std::move(a));
  EXPECT_EQ(b.sample(4, 2, r2), before);
  SmoothNoise c(3, 1.0, NoiseBoundary::kZero);
  c = std::move(b);
  Rng r3(5);
  EXPECT_EQ(c.sample(4, 2, r3), before);
  EXPECT_EQ(c.horizon(), 8);
}

TEST(SmoothNoise, BadParametersThrowNamingTheValue) {
  EXPECT_NE(error_of([] { SmoothNoise(0, 0.01); }).find("horizon must be in [1, 4096], got 0"),
            std::string::npos);
  EXPECT_NE(error_of([] { SmoothNoise(5, std::nan("")); }).find("reg must be finite, got nan"),
            std::string::npos);
  EXPECT_NE(error_of([] { SmoothNoise(5, 0.0); }).find("got 0"), std::string::npos);
  EXPECT_NE(error_of([] { SmoothNoise(5, -1.0, NoiseBoundary::kZero); }).find("got -1"),
            std::string::npos);
  EXPECT_NO_THROW(SmoothNoise(5, 0.0, NoiseBoundary::kZero));  // A has full column rank
  const SmoothNoise noise(5, 0.01);
  Rng rng(1);
  EXPECT_NE(error_of([&] { noise.sample(-1, 2, rng); }).find("got -1"), std::string::npos);
  EXPECT_NE(error_of([&] { noise.sample(1, 0, rng); }).find("got 0"), std::string::npos);
  EXPECT_NE(error_of([&] { noise.sample(1, Eigen::Vector2d(1, -2), rng); }).find("std[1]"),
            std::string::npos);
  EXPECT_THROW(parse_noise_boundary("fixed"), Error);
}

// ---- MPPI ----

JointLimits box_limits(int D, double q, double v) {
  return {Eigen::VectorXd::Constant(D, -q), Eigen::VectorXd::Constant(D, q),
          Eigen::VectorXd::Constant(D, v)};
}

// Franka Panda limits (issue 6).
JointLimits panda_limits() {
  JointLimits l;
  l.upper.resize(7);
  l.lower.resize(7);
  l.velocity.resize(7);
  l.upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  l.lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  l.velocity << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  return l;
}

// Per rollout: w * sum_{t>=1} ||q_t - target||^2.
FunctionCost quadratic_cost(const Eigen::VectorXd& target, double w) {
  return FunctionCost([target, w](const MppiBatch& b) {
    Eigen::VectorXd c(b.samples);
    for (int k = 0; k < b.samples; ++k)
      c(k) =
          w *
          (b.states.middleRows(static_cast<Index>(k) * (b.horizon + 1) + 1, b.horizon).rowwise() -
           target.transpose())
              .squaredNorm();
    return c;
  });
}

// Asserts the control and the state it leads to are within the limits.
void expect_within_limits(const JointLimits& l, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                          int step) {
  for (int j = 0; j < l.dims(); ++j) {
    ASSERT_LE(std::abs(u(j)), l.velocity(j) * (1 + 1e-12)) << "step " << step << " joint " << j;
    ASSERT_GE(q(j), l.lower(j) - 1e-12) << "step " << step << " joint " << j;
    ASSERT_LE(q(j), l.upper(j) + 1e-12) << "step " << step << " joint " << j;
  }
}

TEST(MppiPoint, ReachesGoalAroundDiscObstacleWithoutEnteringIt) {
  const Eigen::Vector2d goal(1, 0), centre(0.5, 0);
  const double radius = 0.15;
  FunctionCost cost([&](const MppiBatch& b) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(b.samples);
    for (int k = 0; k < b.samples; ++k)
      for (int t = 1; t <= b.horizon; ++t) {
        const Eigen::Vector2d q = b.states.row(static_cast<Index>(k) * (b.horizon + 1) + t);
        c(k) += (q - goal).norm();
        if ((q - centre).norm() < radius) c(k) += 1000;
      }
    return c;
  });
  // The cost is in metres per step over 16 steps: lambda 0.1 keeps a few samples in play.
  // Over seeds 1-40 it arrives in 20-36 steps, at least 9 mm from the disc.
  MppiParams p;
  p.lambda = 0.1;
  const JointLimits limits = box_limits(2, 2.0, 1.0);
  Mppi mppi(p, limits, cost);
  Rng rng(1);
  Eigen::VectorXd q = Eigen::Vector2d(0, 0);
  int reached = -1;
  double min_clearance = 1e9, max_lateral = 0;
  for (int step = 0; step < 300 && reached < 0; ++step) {
    const Eigen::VectorXd u = mppi.step(q, rng);
    q += u * p.dt;
    expect_within_limits(limits, q, u, step);
    min_clearance = std::min(min_clearance, (Eigen::Vector2d(q) - centre).norm() - radius);
    max_lateral = std::max(max_lateral, std::abs(q.y()));
    if ((Eigen::Vector2d(q) - goal).norm() < 0.01) reached = step;
  }
  std::printf("reached the goal after %d steps; closest %.3f m from the disc, lateral %.3f m\n",
              reached, min_clearance, max_lateral);
  EXPECT_GE(reached, 0) << "final q " << q.transpose();
  EXPECT_GT(min_clearance, 0);
  EXPECT_GT(max_lateral, radius);  // it went around, not through
}

TEST(MppiPanda, QuadraticCostReachesTargetWithinLimits) {
  const JointLimits limits = panda_limits();
  Eigen::VectorXd q(7), target(7);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  target << 0.8, -0.2, -0.5, -2.0, 0.4, 1.9, -0.3;
  FunctionCost cost = quadratic_cost(target, 10);
  Mppi mppi(MppiParams{}, limits, cost);
  Rng rng(2);
  int reached = -1;
  // 35 to 220 steps over seeds 1-30 (110 for this one).
  for (int step = 0; step < 300 && reached < 0; ++step) {
    const Eigen::VectorXd u = mppi.step(q, rng);
    q += u * mppi.params().dt;
    expect_within_limits(limits, q, u, step);
    if ((q - target).cwiseAbs().maxCoeff() < 0.01) reached = step;
  }
  std::printf("7-D quadratic: within 0.01 rad of the target after %d steps\n", reached);
  EXPECT_GE(reached, 0) << "final error " << (q - target).transpose();
}

TEST(MppiPanda, LimitsHoldWhenTheCostPullsBeyondThem) {
  const JointLimits limits = panda_limits();
  Eigen::VectorXd q(7), target(7);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  target = q;
  target(1) = limits.upper(1) + 1;  // beyond the upper limit
  target(3) = limits.lower(3) - 1;  // beyond the lower limit
  target(0) = limits.upper(0) + 1;  // 3.9 rad away: asks for full speed
  bool rollouts_ok = true;
  FunctionCost inner = quadratic_cost(target, 10);
  FunctionCost cost([&](const MppiBatch& b) {
    for (Index r = 0; r < b.states.rows(); ++r)
      for (int j = 0; j < 7; ++j)
        rollouts_ok &= b.states(r, j) >= limits.lower(j) && b.states(r, j) <= limits.upper(j);
    for (Index r = 0; r < b.controls.rows(); ++r)
      for (int j = 0; j < 7; ++j)
        rollouts_ok &= std::abs(b.controls(r, j)) <= limits.velocity(j) * (1 + 1e-12);
    return inner.evaluate(b);
  });
  MppiParams p;
  p.noise_std = {1.0};
  p.lambda = 10;
  Mppi mppi(p, limits, cost);
  Rng rng(4);
  double max_speed0 = 0;
  for (int step = 0; step < 150; ++step) {
    const Eigen::VectorXd u = mppi.step(q, rng);
    q += u * p.dt;
    expect_within_limits(limits, q, u, step);
    max_speed0 = std::max(max_speed0, std::abs(u(0)));
  }
  EXPECT_TRUE(rollouts_ok);
  // Pressed against the limits: the limit term holds it about a margin (0.05) away, and the
  // last few cm of pull are small beside the noise's cost, so within 3 margins.
  EXPECT_GT(q(1), limits.upper(1) - 0.15);
  EXPECT_LT(q(3), limits.lower(3) + 0.15);
  EXPECT_GT(q(0), limits.upper(0) - 0.15);
  // ... having moved joint 0 near its velocity limit on the way.
  EXPECT_GT(max_speed0, 0.8 * limits.velocity(0));
}

TEST(Mppi, SameSeedSameControlsAndResetStartsOver) {
  const JointLimits limits = panda_limits();
  Eigen::VectorXd q0(7), target(7);
  q0 << 0, -0.7, 0, -2.3, 0, 1.6, 0.8;
  target << 0.5, -0.3, 0.2, -2.0, 0.1, 1.8, 0.0;
  FunctionCost cost = quadratic_cost(target, 10);
  auto run = [&](Mppi& m, std::uint64_t seed) {
    Rng rng(seed);
    Eigen::VectorXd q = q0;
    MatD us(20, 7);
    for (int s = 0; s < 20; ++s) {
      us.row(s) = m.step(q, rng).transpose();
      q += us.row(s).transpose() * m.params().dt;
    }
    return us;
  };
  Mppi a(MppiParams{}, limits, cost), b(MppiParams{}, limits, cost);
  const MatD ua = run(a, 9);
  EXPECT_EQ(run(b, 9), ua);
  a.reset();
  EXPECT_EQ(a.nominal(), MatD::Zero(16, 7));
  EXPECT_EQ(run(a, 9), ua);
  a.reset();
  EXPECT_NE(run(a, 10), ua);
}

TEST(Mppi, ShiftMovesTheNominalByOneStep) {
  const JointLimits limits = box_limits(3, 5.0, 2.0);
  FunctionCost cost = quadratic_cost(Eigen::Vector3d(1, -1, 0.5), 1);
  for (ShiftFill fill : {ShiftFill::kZero, ShiftFill::kRepeat}) {
    MppiParams p;
    p.shift_fill = fill;
    Mppi m(p, limits, cost);
    Rng rng(3);
    const Eigen::VectorXd q = Eigen::Vector3d::Zero();
    m.optimise(q, rng);
    const MatD before = m.nominal();
    ASSERT_GT(before.cwiseAbs().maxCoeff(), 0.01);  // it planned something
    // The first state of the plan is inside the box, so the first control is returned as is.
    const Eigen::VectorXd u = m.shift(q);
    EXPECT_LT((u - before.row(0).transpose()).cwiseAbs().maxCoeff(), 1e-12);
    const int T = p.horizon;
    EXPECT_EQ(m.nominal().topRows(T - 1), before.bottomRows(T - 1));
    if (fill == ShiftFill::kZero)
      EXPECT_EQ(m.nominal().row(T - 1), Eigen::RowVectorXd::Zero(3));
    else
      EXPECT_EQ(m.nominal().row(T - 1), before.row(T - 1));
  }
}

TEST(Mppi, StatsDescribeTheStep) {
  const JointLimits limits = box_limits(2, 2.0, 1.0);
  FunctionCost cost = quadratic_cost(Eigen::Vector2d(1, 1), 1);
  Mppi m(MppiParams{}, limits, cost);
  Rng rng(5);
  m.step(Eigen::Vector2d::Zero(), rng);
  const MppiStats& s = m.stats();
  EXPECT_LE(s.min_cost, s.mean_cost);
  EXPECT_LE(s.min_cost, s.nominal_cost);
  EXPECT_GE(s.ess, 1);
  EXPECT_LE(s.ess, m.params().samples);
  EXPECT_EQ(s.infeasible, 0);
  EXPECT_GT(s.seconds, 0);
  EXPECT_LE(s.cost_seconds, s.seconds);
}

TEST(Mppi, InfeasibleRolloutsWeighNothing) {
  const JointLimits limits = box_limits(1, 2.0, 1.0);
  // Every rollout that moves left anywhere is infeasible; the rest pay for distance to 1.
  FunctionCost cost([](const MppiBatch& b) {
    Eigen::VectorXd c(b.samples);
    for (int k = 0; k < b.samples; ++k) {
      const auto u = b.controls.middleRows(static_cast<Index>(k) * b.horizon, b.horizon);
      c(k) = u.minCoeff() < 0
                 ? std::numeric_limits<double>::infinity()
                 : (b.states.middleRows(static_cast<Index>(k) * (b.horizon + 1), b.horizon + 1)
                        .array() -
                    1)
                       .square()
                       .sum();
    }
    return c;
  });
  Mppi m(MppiParams{}, limits, cost);
  Rng rng(6);
  m.optimise(Eigen::VectorXd::Zero(1), rng);
  EXPECT_GT(m.stats().infeasible, 0);
  EXPECT_GE(m.nominal().minCoeff(), 0);  // only the feasible (never-left) sequences count
  EXPECT_GT(m.nominal().maxCoeff(), 0);

  FunctionCost all_inf([](const MppiBatch& b) {
    return Eigen::VectorXd::Constant(b.samples, std::numeric_limits<double>::infinity());
  });
  Mppi stuck(MppiParams{}, limits, all_inf);
  stuck.optimise(Eigen::VectorXd::Zero(1), rng);
  EXPECT_EQ(stuck.stats().infeasible, stuck.params().samples);
  EXPECT_EQ(stuck.nominal(), MatD::Zero(16, 1));  // nothing to learn from: kept
}

// kRelative reads lambda in units of the cost spread: scaling the cost changes nothing (the
// built-in terms, which would not scale, are off). kAbsolute does change.
TEST(Mppi, RelativeLambdaIgnoresTheCostScale) {
  const JointLimits limits = panda_limits();
  Eigen::VectorXd q0(7), target(7);
  q0 << 0, -0.7, 0, -2.3, 0, 1.6, 0.8;
  target << 0.5, -0.3, 0.2, -2.0, 0.1, 1.8, 0.0;
  auto run = [&](LambdaMode mode, double scale) {
    MppiParams p;
    p.lambda_mode = mode;
    p.smoothness_weight = p.control_weight = p.limit_weight = 0;
    FunctionCost cost = quadratic_cost(target, scale);
    Mppi m(p, limits, cost);
    Rng rng(12);
    Eigen::VectorXd q = q0;
    double ess = 0;
    for (int s = 0; s < 10; ++s) {
      q += m.step(q, rng) * p.dt;
      ess += m.stats().ess / 10;
    }
    return std::make_pair(q, ess);
  };
  const auto [rel1, ess1] = run(LambdaMode::kRelative, 1);
  const auto [rel1000, ess1000] = run(LambdaMode::kRelative, 1000);
  EXPECT_LT((rel1 - rel1000).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(ess1, ess1000, 1e-6);
  EXPECT_GT(ess1, 3);  // the median weighs e^-1: many samples count
  const auto [abs1, aess1] = run(LambdaMode::kAbsolute, 1);
  const auto [abs1000, aess1000] = run(LambdaMode::kAbsolute, 1000);
  EXPECT_GT((abs1 - abs1000).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(aess1000, aess1);  // a sharper cost at the same lambda: fewer samples count
}

TEST(MppiParams, FromConfigReadsKeysAndNamesBadOnes) {
  const Config good = Config::parse(
      "mppi: {samples: 32, horizon: 10, dt: 0.1, lambda: 0.5, lambda_mode: relative, iterations: "
      "2, noise_std: [0.1, "
      "0.2], noise_reg: 0, noise_boundary: zero, smoothness_weight: 1, control_weight: 2, "
      "limit_weight: 3, limit_margin: 0.2, shift_fill: repeat}",
      "m.yaml");
  const MppiParams p = MppiParams::from_config(good.section("mppi"), 2);
  good.check_unknown_keys();
  EXPECT_EQ(p.samples, 32);
  EXPECT_EQ(p.horizon, 10);
  EXPECT_EQ(p.dt, 0.1);
  EXPECT_EQ(p.lambda, 0.5);
  EXPECT_EQ(p.lambda_mode, LambdaMode::kRelative);
  EXPECT_EQ(p.iterations, 2);
  EXPECT_EQ(p.noise_std, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(p.noise_reg, 0);
  EXPECT_EQ(p.noise_boundary, NoiseBoundary::kZero);
  EXPECT_EQ(p.smoothness_weight, 1);
  EXPECT_EQ(p.control_weight, 2);
  EXPECT_EQ(p.limit_weight, 3);
  EXPECT_EQ(p.limit_margin, 0.2);
  EXPECT_EQ(p.shift_fill, ShiftFill::kRepeat);
  EXPECT_NO_THROW(p.validate(2));

  const MppiParams d = MppiParams::from_config(Config().section("mppi"), 7);
  EXPECT_NO_THROW(d.validate(7));

  auto bad = [](const std::string& yaml, int dims = 7) {
    return error_of([&] {
      MppiParams::from_config(Config::parse("mppi: {" + yaml + "}", "m.yaml").section("mppi"),
                              dims);
    });
  };
  EXPECT_NE(bad("samples: 1").find("m.yaml: mppi.samples"), std::string::npos);
  EXPECT_NE(bad("horizon: 0").find("mppi.horizon"), std::string::npos);
  EXPECT_NE(bad("dt: 0").find("mppi.dt"), std::string::npos);
  EXPECT_NE(bad("lambda: -1").find("mppi.lambda"), std::string::npos);
  EXPECT_NE(bad("lambda_mode: auto").find("mppi.lambda_mode"), std::string::npos);
  EXPECT_NE(bad("noise_std: [1, 2, 3]").find("m.yaml: mppi.noise_std: expected 1 value or 7"),
            std::string::npos);
  EXPECT_NE(bad("noise_std: [-1]").find("mppi.noise_std"), std::string::npos);
  EXPECT_NE(bad("noise_reg: 0").find("m.yaml: mppi.noise_reg"), std::string::npos);
  EXPECT_NE(bad("noise_boundary: fixed").find("mppi.noise_boundary"), std::string::npos);
  EXPECT_NE(bad("shift_fill: last").find("mppi.shift_fill"), std::string::npos);
  EXPECT_NE(bad("limit_margin: -0.1").find("mppi.limit_margin"), std::string::npos);
  EXPECT_NE(bad("iterations: abc").find("mppi.iterations"), std::string::npos);
}

TEST(Mppi, BadInputsThrowNamingTheProblem) {
  FunctionCost zero([](const MppiBatch& b) { return Eigen::VectorXd::Zero(b.samples); });
  JointLimits l = box_limits(3, 1.0, 1.0);
  l.lower(1) = 2;
  EXPECT_NE(error_of([&] { Mppi(MppiParams{}, l, zero); }).find("joint 1"), std::string::npos);
  l = box_limits(3, 1.0, 1.0);
  l.velocity(2) = 0;
  EXPECT_NE(error_of([&] { Mppi(MppiParams{}, l, zero); }).find("joint 2"), std::string::npos);
  MppiParams p;
  p.noise_std = {1, 2};
  EXPECT_NE(error_of([&] { Mppi(p, box_limits(3, 1, 1), zero); }).find("noise_std"),
            std::string::npos);
  p = MppiParams{};
  p.samples = 1;
  EXPECT_NE(error_of([&] { Mppi(p, box_limits(3, 1, 1), zero); }).find("samples"),
            std::string::npos);

  Mppi m(MppiParams{}, box_limits(3, 1, 1), zero);
  Rng rng(1);
  EXPECT_NE(error_of([&] { m.step(Eigen::Vector2d::Zero(), rng); }).find("expected 3"),
            std::string::npos);
  EXPECT_THROW(m.step(Eigen::Vector3d(0, std::nan(""), 0), rng), Error);
  FunctionCost short_cost([](const MppiBatch& b) { return Eigen::VectorXd::Zero(b.samples - 1); });
  Mppi ms(MppiParams{}, box_limits(3, 1, 1), short_cost);
  EXPECT_NE(error_of([&] { ms.step(Eigen::Vector3d::Zero(), rng); }).find("expected one per"),
            std::string::npos);
  FunctionCost nan_cost(
      [](const MppiBatch& b) { return Eigen::VectorXd::Constant(b.samples, std::nan("")); });
  Mppi mn(MppiParams{}, box_limits(3, 1, 1), nan_cost);
  EXPECT_NE(error_of([&] { mn.step(Eigen::Vector3d::Zero(), rng); }).find("NaN"),
            std::string::npos);
}

// The controller's own time per control step at the defaults, D = 7, with a free cost. Issue 6
// asks for >= 10 steps/s with the collision net in the loop; this is what the net has left.
TEST(MppiTiming, DefaultStepWithoutTheCostIsFast) {
  FunctionCost zero([](const MppiBatch& b) { return Eigen::VectorXd::Zero(b.samples); });
  Mppi m(MppiParams{}, panda_limits(), zero);
  Rng rng(8);
  Eigen::VectorXd q(7);
  q << 0, -0.7, 0, -2.3, 0, 1.6, 0.8;
  std::vector<double> t;
  for (int s = 0; s < 200; ++s) {
    q += m.step(q, rng) * m.params().dt;
    t.push_back(m.stats().seconds - m.stats().cost_seconds);
  }
  std::nth_element(t.begin(), t.begin() + 100, t.end());
  std::printf("MPPI step without the cost (K %d, T %d, D 7): median %.3f ms over 200 steps\n",
              m.params().samples, m.params().horizon, t[100] * 1e3);
  EXPECT_LT(t[100], 0.1);
}

}  // namespace
}  // namespace nerp::plan
