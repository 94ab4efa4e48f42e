#pragma once
// MPPI (Williams et al., information-theoretic model predictive path integral control) in
// joint space, for any state dimension D (the Panda has D = 7).
//
// State q (D), controls u_t = joint velocities over a horizon of T steps of dt seconds. The
// model is the integrator q_{t+1} = clamp(q_t + clamp(u_t, ±v_max) dt, q_min, q_max). Each
// optimisation draws K control sequences u + eps_k (eps_k: SmoothNoise, per-joint std; sample 0
// is the nominal itself, so the update can never be worse than standing by it), rolls them out,
// and scores all K at once: the user's MppiCost (one batched call, so a collision net can run
// over every rollout state in one pass) plus the controller's own terms (control smoothness,
// control magnitude, joint-limit proximity). The weights w_k = exp(-(S_k - min S) / lambda),
// normalised, average the sampled sequences into the new nominal. Averaging *applied*
// controls (after both clamps) keeps the nominal inside the limits: each sampled trajectory is
// inside the joint box, and a weighted mean of them is too.
//
// Receding horizon: step(q, rng) optimises, returns the first control and shifts the nominal
// by one step. Randomness comes only from the caller's Rng (seed it, e.g. Rng(seed).split(
// "mppi")): same seed and same costs give the same controls.
#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/rng.h"
#include "core/tensor.h"
#include "plan/smooth_noise.h"

namespace nerp::plan {

// What fills the last step after the nominal sequence shifts by one.
enum class ShiftFill { kZero, kRepeat };
// How lambda is read. kAbsolute: in cost units (Williams et al.). kRelative: in units of the
// iteration's spread median(S) - min(S), so the same lambda gives the same weight profile
// whatever the cost's scale (a collision penalty of 1e3 or a distance in metres); with
// lambda 1 the median rollout weighs e^-1 of the best. It keeps discriminating however close
// to the optimum, so the noise never averages out and the state jitters by about the noise's
// step instead of settling (README, "The Panda executor, measured"). For costs of unknown
// scale, not for a precise final approach.
enum class LambdaMode { kAbsolute, kRelative };

struct MppiParams {
  int samples = 64;   // K sampled control sequences per iteration (sample 0: the nominal)
  int horizon = 16;   // T control steps
  double dt = 0.05;   // seconds per step (horizon 0.8 s)
  double lambda = 1;  // temperature: a cost lambda above the best weighs e^-1 of the best's
  LambdaMode lambda_mode = LambdaMode::kAbsolute;
  int iterations = 1;  // optimisation passes per control step
  // Per-joint noise std (rad/s, the largest per-step marginal std): one value for every joint,
  // or D values.
  std::vector<double> noise_std{0.5};
  double noise_reg = 0.01;  // reg of the smooth noise's precision (small: smoother samples)
  NoiseBoundary noise_boundary = NoiseBoundary::kFree;
  // Built-in cost terms, summed over the horizon of every rollout:
  double smoothness_weight = 0.1;  // * ||u_{t+1} - u_t||^2, and ||u_0 - last executed||^2
  double control_weight = 0.01;    // * ||u_t||^2
  // * sum over joints of (1 - distance to the nearer limit / limit_margin)^2 inside the margin
  double limit_weight = 10;
  double limit_margin = 0.05;  // rad; 0 turns the term off
  ShiftFill shift_fill = ShiftFill::kZero;

  // Keys as the fields (lambda_mode: absolute|relative, noise_boundary: free|zero,
  // shift_fill: zero|repeat). dims: the state dimension D, to check noise_std's length.
  // Throws nerp::Error naming the file and key.
  static MppiParams from_config(const Config& section, int dims);
  // Throws nerp::Error "mppi: <field> ..." for a value from_config would reject.
  void validate(int dims) const;
  std::string summary() const;  // one line for logs
};

// Joint box and velocity limits, each (D).
struct JointLimits {
  Eigen::VectorXd lower;     // rad
  Eigen::VectorXd upper;     // rad
  Eigen::VectorXd velocity;  // rad/s, > 0
  int dims() const { return static_cast<int>(lower.size()); }
  // Same sizes >= 1, finite, lower < upper, velocity > 0; else nerp::Error naming the joint.
  void validate() const;
};

// All K rollouts of one iteration.
struct MppiBatch {
  int samples = 0;  // K
  int horizon = 0;  // T
  MatD states;      // (K*(T+1), D) row k*(T+1) + t; t = 0 is the current state
  MatD controls;    // (K*T, D) row k*T + t: the applied control (q_{t+1} - q_t) / dt
};

// The task cost, evaluated over every rollout in one call.
class MppiCost {
 public:
  virtual ~MppiCost() = default;
  // returns: (K) total cost of each rollout; +inf marks an infeasible rollout (weight 0),
  // NaN is an error.
  virtual Eigen::VectorXd evaluate(const MppiBatch& batch) = 0;
};

// An MppiCost from a function (tests, simple tasks).
class FunctionCost : public MppiCost {
 public:
  using Fn = std::function<Eigen::VectorXd(const MppiBatch&)>;
  explicit FunctionCost(Fn fn) : fn_(std::move(fn)) {}
  Eigen::VectorXd evaluate(const MppiBatch& batch) override { return fn_(batch); }

 private:
  Fn fn_;
};

// Of the last step's last iteration (costs include the built-in terms).
struct MppiStats {
  double min_cost = 0;      // over the K rollouts
  double mean_cost = 0;     // over the finite ones
  double nominal_cost = 0;  // of sample 0, the nominal before the update
  int infeasible = 0;       // rollouts with infinite cost
  double ess = 0;           // effective sample size 1 / sum w_k^2, in [1, K]
  double lambda = 0;        // the temperature used, in cost units
  double seconds = 0;       // the whole step (all iterations), wall clock
  double cost_seconds = 0;  // of that, inside MppiCost::evaluate
};

class Mppi {
 public:
  // cost: not owned; must outlive the controller. throws: nerp::Error for invalid params or
  // limits, or limits whose dimension does not match noise_std.
  Mppi(const MppiParams& params, const JointLimits& limits, MppiCost& cost);

  // Optimises from q (D), returns the first control (D) and shifts the nominal. The control
  // respects the velocity limits, and q + u dt stays inside the joint box (q outside the box
  // is first clamped into it). throws: nerp::Error for a q of the wrong size or not finite,
  // or a cost of the wrong size or NaN.
  Eigen::VectorXd step(const Eigen::VectorXd& q, Rng& rng);

  // The two halves of step(): `iterations` MPPI updates of the nominal from q (D) ...
  void optimise(const Eigen::VectorXd& q, Rng& rng);
  // ... and taking the first control for q (D) (clamped as in step()) while shifting by one.
  Eigen::VectorXd shift(const Eigen::VectorXd& q);

  // Zero nominal and zero last control, as after construction.
  void reset();

  const MatD& nominal() const { return nominal_; }      // (T, D) planned controls
  MatD nominal_states(const Eigen::VectorXd& q) const;  // (T+1, D) the nominal rolled out from q
  const MppiStats& stats() const { return stats_; }
  const MppiParams& params() const { return params_; }
  const JointLimits& limits() const { return limits_; }
  int dims() const { return limits_.dims(); }

 private:
  static MppiParams checked(const MppiParams& params, const JointLimits& limits);
  Eigen::VectorXd clamp_state(const Eigen::VectorXd& q) const;  // (D) into the joint box
  void iterate(const Eigen::VectorXd& q, Rng& rng);             // one update of nominal_
  Eigen::VectorXd builtin_costs() const;                        // (K) for batch_

  MppiParams params_;
  JointLimits limits_;
  MppiCost* cost_;
  SmoothNoise noise_;
  Eigen::VectorXd noise_std_;  // (D)
  MatD nominal_;               // (T, D)
  Eigen::VectorXd last_u_;     // (D) last executed control, for the smoothness term
  MppiBatch batch_;            // reused between iterations
  MppiStats stats_;
};

}  // namespace nerp::plan
