#pragma once
// Inverse kinematics of the Panda's TCP pose (position and orientation): damped least squares
// with Sugihara's error-scaled damping, the joints clamped to their limits every iteration, and
// random restarts inside the limits when a start stalls (a limit or a singularity). The first
// start is the caller's seed (e.g. the current joint state), so consecutive nearby targets get
// continuous solutions.
#include <Eigen/Geometry>

#include <optional>
#include <string>

#include "core/config.h"
#include "core/rng.h"
#include "sim/panda_kinematics.h"

namespace nerp::sim {

struct IkOptions {
  int max_iterations = 60;           // per start
  int max_restarts = 30;             // random starts after the seed's
  double position_tolerance = 1e-4;  // metres
  double angle_tolerance = 1e-3;     // radians
  double orientation_weight = 0.3;   // metres per radian in the error the solver minimises
  double damping_bias = 1e-6;        // added to the error-scaled damping (keeps it invertible)
  double max_step = 0.5;             // largest joint change per iteration, radians

  // Keys as the fields; an absent key keeps its value in `defaults`. The ranges are validate()'s
  // (one source of truth). Throws nerp::Error "<file>: <section>.<key>: ...".
  static IkOptions from_config(const Config& section, const IkOptions& defaults);
  // Throws nerp::Error "<prefix><field>: expected ..., got ..." for a value out of its range.
  void validate(const std::string& prefix = "ik.") const;
};

struct IkResult {
  bool success = false;                 // both errors within the tolerances
  PandaJoints q = PandaJoints::Zero();  // (7) the best solution found, always within the limits
  double position_error = 0;            // metres, |p_target - p(q)|
  double angle_error = 0;               // radians, angle of R_target * R(q)^T
  int iterations = 0;                   // over all starts
  int restarts = 0;                     // random starts used
};

class PandaIk {
 public:
  // Keeps a copy of the kinematics. Throws nerp::Error when the options are invalid.
  explicit PandaIk(const PandaKinematics& kinematics, const IkOptions& options = {});

  const IkOptions& options() const { return options_; }
  const PandaKinematics& kinematics() const { return kin_; }

  // target: TCP frame -> table frame. seed: (7) first start, clamped into the limits. Restarts
  // draw from rng (the result is a function of the rng state). Never throws on an unreachable
  // target: it returns success = false with the closest q it found.
  IkResult solve(const Eigen::Isometry3d& target, const PandaJoints& seed, Rng& rng) const;
  // The same, starting from the middle of the joint ranges.
  IkResult solve(const Eigen::Isometry3d& target, Rng& rng) const;
  // Resolved-rate tracking of a nearby TCP pose from q (7): damped least squares with a fixed
  // damping, so that near a singularity the joints move little instead of jumping to another
  // branch (solve()'s error-scaled damping vanishes as the error does, which made 1 cm steps
  // of a straight line jump by up to 0.65 rad). The tolerances are options()'.
  // ensures: the joints within the limits that reach target, or nullopt when 50 steps do not.
  std::optional<PandaJoints> track(PandaJoints q, const Eigen::Isometry3d& target) const;

  // (7) a uniform random configuration within the limits.
  static PandaJoints random_joints(Rng& rng);
  // Position error (m) and angle error (rad) of pose `a` against `b`.
  static std::pair<double, double> pose_error(const Eigen::Isometry3d& a,
                                              const Eigen::Isometry3d& b);

 private:
  // One damped-least-squares descent from q (updated in place); returns the iterations used.
  int descend(const Eigen::Isometry3d& target, PandaJoints& q, IkResult& best) const;

  PandaKinematics kin_;
  IkOptions options_;
};

}  // namespace nerp::sim
