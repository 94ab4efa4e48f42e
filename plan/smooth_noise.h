#pragma once
// Smooth exploration noise for control sequences over a horizon of T steps (CHOMP / STOMP).
//
// The noise is eps ~ N(0, s^2 P^{-1}) with the precision P = A^T A + reg * I, where A is the
// second-difference (acceleration) matrix of the sequence. Large second differences are
// expensive under P, so samples bend slowly instead of jittering like white noise. P is banded
// (bandwidth 2) and is factorised once with SuiteSparse CHOLMOD, P = L L^T; a sample is
// x = L^{-T} z with z ~ N(0, I), whose covariance is (L L^T)^{-1} = P^{-1}.
//
// Two boundary conditions, because they explore differently:
//   kFree: A is (T-2) x T, the interior second differences only. Constant offsets and linear
//          ramps are penalised by reg alone, so they dominate the samples; every step, the
//          first included, is explored. The right choice for MPPI, whose first control is the
//          one executed.
//   kZero: A is (T+2) x T, CHOMP's matrix: the sequence is padded with two zeros on each side
//          (zero positions and velocities before and after the horizon), so samples vanish
//          towards both ends. For trajectories whose end points are fixed.
// Samples are scaled so that the largest per-step marginal std is the requested one (the
// covariance is normalised by the maximum diagonal of P^{-1}); no step is noisier than asked.
#include <Eigen/Core>

#include <memory>
#include <string>

#include "core/rng.h"
#include "core/tensor.h"

namespace nerp::plan {

enum class NoiseBoundary { kFree, kZero };

// "free" / "zero"; parse throws nerp::Error naming the text.
std::string to_string(NoiseBoundary b);
NoiseBoundary parse_noise_boundary(const std::string& text);

class SmoothNoise {
 public:
  // requires: horizon >= 1; reg finite, reg > 0 for kFree (its A has a null space), reg >= 0
  //           for kZero. throws: nerp::Error naming the value.
  SmoothNoise(int horizon, double reg, NoiseBoundary boundary = NoiseBoundary::kFree);
  ~SmoothNoise();
  SmoothNoise(SmoothNoise&&) noexcept;
  SmoothNoise& operator=(SmoothNoise&&) noexcept;
  SmoothNoise(const SmoothNoise&) = delete;
  SmoothNoise& operator=(const SmoothNoise&) = delete;

  int horizon() const { return horizon_; }
  double reg() const { return reg_; }
  NoiseBoundary boundary() const { return boundary_; }

  // (count*T, dims): row k*T + t is step t of sample k; every column of every sample is an
  // independent draw with covariance cov(), i.e. largest per-step marginal std 1.
  // Draws count*dims*T normals from rng in a fixed order (same seed, same samples).
  // requires: count >= 0, dims >= 1. Not thread-safe on one object (CHOLMOD's workspace).
  MatD sample(int count, int dims, Rng& rng) const;
  // (count*T, D) as above with column d scaled by std(d) >= 0 (finite): its largest per-step
  // marginal std is std(d). std: (D).
  MatD sample(int count, const Eigen::VectorXd& std, Rng& rng) const;

  // (T, T) the covariance of one unit sample column: P^{-1} / max_t (P^{-1})_tt.
  const MatD& covariance() const { return cov_; }
  // (T, T) the precision P = A^T A + reg I, dense (for inspection and tests).
  MatD precision() const;

 private:
  struct Impl;  // CHOLMOD common and factor (smooth_noise.cpp)
  int horizon_;
  double reg_;
  NoiseBoundary boundary_;
  double scale_ = 1;  // 1 / sqrt(max diagonal of P^{-1})
  MatD cov_;          // (T, T)
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::plan
