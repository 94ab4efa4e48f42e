#include "sim/panda_ik.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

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

void IkOptions::validate() const {
  NERP_CHECK(max_iterations >= 1,
             "ik.max_iterations: expected >= 1, got " + std::to_string(max_iterations));
  NERP_CHECK(max_restarts >= 0,
             "ik.max_restarts: expected >= 0, got " + std::to_string(max_restarts));
  NERP_CHECK(position_tolerance > 0,
             "ik.position_tolerance: expected > 0, got " + std::to_string(position_tolerance));
  NERP_CHECK(angle_tolerance > 0,
             "ik.angle_tolerance: expected > 0, got " + std::to_string(angle_tolerance));
  NERP_CHECK(orientation_weight > 0,
             "ik.orientation_weight: expected > 0, got " + std::to_string(orientation_weight));
  NERP_CHECK(damping_bias > 0,
             "ik.damping_bias: expected > 0, got " + std::to_string(damping_bias));
  NERP_CHECK(max_step > 0, "ik.max_step: expected > 0, got " + std::to_string(max_step));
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

}  // namespace nerp::sim
