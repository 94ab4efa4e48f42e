#include "sim/panda_ik.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/field_check.h"

namespace nerp::sim {
namespace {

// (6) the twist that moves `current` onto `target`: position difference, then the rotation
// vector of target * current^T, both in the table frame.
Eigen::Matrix<double, 6, 1> pose_twist(const Eigen::Isometry3d& target,
                                       const Eigen::Isometry3d& current) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd aa(target.linear() * current.linear().transpose());
  e.tail<3>() = aa.axis() * aa.angle();
  return e;
}

}  // namespace

IkOptions IkOptions::from_config(const Config& s, const IkOptions& defaults) {
  IkOptions o = defaults;
  o.max_iterations = s.get_int("max_iterations", o.max_iterations);
  o.max_restarts = s.get_int("max_restarts", o.max_restarts);
  o.position_tolerance = s.get_double("position_tolerance", o.position_tolerance);
  o.angle_tolerance = s.get_double("angle_tolerance", o.angle_tolerance);
  o.orientation_weight = s.get_double("orientation_weight", o.orientation_weight);
  o.damping_bias = s.get_double("damping_bias", o.damping_bias);
  o.max_step = s.get_double("max_step", o.max_step);
  o.validate(s.file() + ": " + (s.path().empty() ? "" : s.path() + "."));
  return o;
}

void IkOptions::validate(const std::string& prefix) const {
  auto check = [&](bool ok, const char* name, double v, const char* expected) {
    require_field(ok, prefix, name, v, expected);
  };
  // Written so that NaN fails every check.
  check(max_iterations >= 1 && max_iterations <= 100000, "max_iterations", max_iterations,
        "an integer in [1, 100000]");
  check(max_restarts >= 0 && max_restarts <= 100000, "max_restarts", max_restarts,
        "an integer in [0, 100000]");
  check(position_tolerance >= 1e-9 && position_tolerance <= 1, "position_tolerance",
        position_tolerance, "metres in [1e-9, 1]");
  check(angle_tolerance >= 1e-9 && angle_tolerance <= 1, "angle_tolerance", angle_tolerance,
        "radians in [1e-9, 1]");
  check(orientation_weight > 0 && orientation_weight <= 100, "orientation_weight",
        orientation_weight, "metres per radian in (0, 100]");
  // > 0: the damping keeps the normal equations invertible at the goal, where the error is 0.
  check(damping_bias > 0 && damping_bias <= 1, "damping_bias", damping_bias, "a value in (0, 1]");
  check(max_step >= 1e-6 && max_step <= 10, "max_step", max_step, "radians in [1e-6, 10]");
}

PandaIk::PandaIk(const PandaKinematics& kinematics, const IkOptions& options)
    : kin_(kinematics), options_(options) {
  options_.validate();
}

std::pair<double, double> PandaIk::pose_error(const Eigen::Isometry3d& a,
                                              const Eigen::Isometry3d& b) {
  const double pos = (a.translation() - b.translation()).norm();
  const double ang = Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
  return {pos, std::abs(ang)};
}

PandaJoints PandaIk::random_joints(Rng& rng) {
  const PandaJoints& lo = PandaKinematics::lower_limits();
  const PandaJoints& hi = PandaKinematics::upper_limits();
  PandaJoints q;
  for (int i = 0; i < kPandaDof; ++i) q[i] = rng.uniform(lo[i], hi[i]);
  return q;
}

int PandaIk::descend(const Eigen::Isometry3d& target, PandaJoints& q, IkResult& best) const {
  const IkOptions& o = options_;
  // The solver minimises E = e^T W e with orientation scaled to metres, so one damping serves
  // both parts; the damping is E itself plus a bias (Sugihara 2011), which is large far from the
  // goal (robust steps) and vanishes at it (Gauss-Newton's fast final convergence).
  Eigen::Matrix<double, 6, 1> w;
  w << 1, 1, 1, o.orientation_weight, o.orientation_weight, o.orientation_weight;
  const Eigen::Matrix<double, 6, 1> w2 = w.cwiseProduct(w);
  Eigen::Isometry3d tcp;
  PandaJacobian jac;
  int it = 0;
  for (;; ++it) {
    kin_.tcp_and_jacobian(q, tcp, jac);
    const Eigen::Matrix<double, 6, 1> e = pose_twist(target, tcp);
    const double pos = e.head<3>().norm(), ang = e.tail<3>().norm();
    // Rank by the same weighted error the solver minimises.
    const double score = pos + o.orientation_weight * ang;
    const double best_score = best.position_error + o.orientation_weight * best.angle_error;
    const bool ok = pos <= o.position_tolerance && ang <= o.angle_tolerance;
    if (ok || (!best.success && score < best_score)) {
      best.q = q;
      best.position_error = pos;
      best.angle_error = ang;
      best.success = ok;
    }
    if (ok || it >= o.max_iterations) break;
    const double energy = e.dot(w2.cwiseProduct(e));
    // (7, 7) normal equations J^T W J + lambda I.
    Eigen::Matrix<double, kPandaDof, kPandaDof> h = jac.transpose() * w2.asDiagonal() * jac;
    h.diagonal().array() += energy + o.damping_bias;
    const PandaJoints g = jac.transpose() * w2.cwiseProduct(e);  // (7)
    PandaJoints dq = h.llt().solve(g);
    const double biggest = dq.cwiseAbs().maxCoeff();
    if (biggest > o.max_step) dq *= o.max_step / biggest;
    q = PandaKinematics::clamp(q + dq);
  }
  return it;
}

IkResult PandaIk::solve(const Eigen::Isometry3d& target, const PandaJoints& seed, Rng& rng) const {
  IkResult best;
  best.position_error = std::numeric_limits<double>::infinity();
  best.angle_error = std::numeric_limits<double>::infinity();
  PandaJoints q = PandaKinematics::clamp(seed);
  for (int start = 0;; ++start) {
    best.iterations += descend(target, q, best);
    if (best.success || start >= options_.max_restarts) break;
    q = random_joints(rng);
    ++best.restarts;
  }
  return best;
}

IkResult PandaIk::solve(const Eigen::Isometry3d& target, Rng& rng) const {
  const PandaJoints mid = (PandaKinematics::lower_limits() + PandaKinematics::upper_limits()) / 2;
  return solve(target, mid, rng);
}

std::optional<PandaJoints> PandaIk::track(PandaJoints q, const Eigen::Isometry3d& target) const {
  constexpr double kDamping = 0.02, kMaxStep = 0.05;
  constexpr int kIterations = 50;
  const IkOptions& o = options_;
  Eigen::Isometry3d tcp;
  PandaJacobian jac;
  for (int it = 0; it <= kIterations; ++it) {
    kin_.tcp_and_jacobian(q, tcp, jac);
    Eigen::Matrix<double, 6, 1> e;  // (6) position error; rotation vector of R_t R^T
    e.head<3>() = target.translation() - tcp.translation();
    const Eigen::AngleAxisd aa(target.linear() * tcp.linear().transpose());
    e.tail<3>() = aa.axis() * aa.angle();
    if (e.head<3>().norm() < o.position_tolerance && std::abs(aa.angle()) < o.angle_tolerance)
      return q;
    if (it == kIterations) break;
    const Eigen::Matrix<double, 6, 6> jjt =
        jac * jac.transpose() + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    PandaJoints dq = jac.transpose() * jjt.ldlt().solve(e);
    const double biggest = dq.cwiseAbs().maxCoeff();
    if (biggest > kMaxStep) dq *= kMaxStep / biggest;
    q = PandaKinematics::clamp(q + dq);
  }
  return std::nullopt;
}

}  // namespace nerp::sim
