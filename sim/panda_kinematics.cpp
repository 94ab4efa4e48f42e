#include "sim/panda_kinematics.h"

#include <cmath>

namespace nerp::sim {
namespace {

struct Dh {
  double a, d, alpha;
};

// Franka's modified-DH table (a_{i-1}, d_i, alpha_{i-1} per joint i), metres and radians.
constexpr double kPi = 3.14159265358979323846;
constexpr std::array<Dh, kPandaDof> kDh = {{{0, kPandaShoulderHeight, 0},
                                            {0, 0, -kPi / 2},
                                            {0, 0.316, kPi / 2},
                                            {0.0825, 0, kPi / 2},
                                            {-0.0825, 0.384, -kPi / 2},
                                            {0, 0, kPi / 2},
                                            {0.088, 0, kPi / 2}}};
constexpr double kFlangeD = 0.107;
constexpr double kHandYaw = -kPi / 4;  // the hand is mounted rotated about the flange's z

// RotX(alpha) * TransX(a) * RotZ(theta) * TransZ(d), written out (Craig's link transform).
Eigen::Isometry3d craig(const Dh& p, double theta) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(p.alpha), sa = std::sin(p.alpha);
  Eigen::Isometry3d t;
  t.linear() << ct, -st, 0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca;
  t.translation() << p.a, -sa * p.d, ca * p.d;
  t.makeAffine();
  return t;
}

Eigen::Isometry3d flange_to_tcp() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(kHandYaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() << 0, 0, kPandaTcpOffset;  // along z, which the yaw leaves unchanged
  return t;
}

PandaJoints make(std::initializer_list<double> v) {
  PandaJoints q;
  int i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

}  // namespace

PandaKinematics::PandaKinematics(const PandaConfig& config) : config_(config) {}

PandaFrames PandaKinematics::forward(const PandaJoints& q) const {
  PandaFrames f;
  f.frame[0] = config_.base;
  for (int i = 0; i < kPandaDof; ++i) f.frame[i + 1] = f.frame[i] * craig(kDh[i], q[i]);
  Eigen::Isometry3d flange = f.frame[kPandaDof];
  flange.translation() += flange.linear().col(2) * kFlangeD;
  f.frame[8] = flange;
  Eigen::Isometry3d hand = flange;
  hand.linear() =
      flange.linear() * Eigen::AngleAxisd(kHandYaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  f.frame[9] = hand;
  Eigen::Isometry3d tcp = hand;
  tcp.translation() += hand.linear().col(2) * kPandaTcpOffset;
  f.frame[10] = tcp;
  return f;
}

Eigen::Isometry3d PandaKinematics::tcp(const PandaJoints& q) const {
  Eigen::Isometry3d t = config_.base;
  for (int i = 0; i < kPandaDof; ++i) t = t * craig(kDh[i], q[i]);
  t.translation() += t.linear().col(2) * kFlangeD;
  return t * flange_to_tcp();
}

void PandaKinematics::tcp_and_jacobian(const PandaJoints& q, Eigen::Isometry3d& tcp,
                                       PandaJacobian& jac) const {
  std::array<Eigen::Vector3d, kPandaDof> axis, origin;
  Eigen::Isometry3d t = config_.base;
  for (int i = 0; i < kPandaDof; ++i) {
    t = t * craig(kDh[i], q[i]);
    axis[i] = t.linear().col(2);
    origin[i] = t.translation();
  }
  t.translation() += t.linear().col(2) * kFlangeD;
  tcp = t * flange_to_tcp();
  const Eigen::Vector3d p = tcp.translation();
  for (int i = 0; i < kPandaDof; ++i) {
    jac.block<3, 1>(0, i) = axis[i].cross(p - origin[i]);
    jac.block<3, 1>(3, i) = axis[i];
  }
}

PandaJacobian PandaKinematics::jacobian(const PandaJoints& q) const {
  Eigen::Isometry3d tcp;
  PandaJacobian jac;
  tcp_and_jacobian(q, tcp, jac);
  return jac;
}

const PandaJoints& PandaKinematics::lower_limits() {
  static const PandaJoints v =
      make({-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973});
  return v;
}
const PandaJoints& PandaKinematics::upper_limits() {
  static const PandaJoints v = make({2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973});
  return v;
}
const PandaJoints& PandaKinematics::velocity_limits() {
  static const PandaJoints v = make({2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61});
  return v;
}

bool PandaKinematics::within_limits(const PandaJoints& q, double tolerance) {
  return (q.array() >= lower_limits().array() - tolerance).all() &&
         (q.array() <= upper_limits().array() + tolerance).all();
}

PandaJoints PandaKinematics::clamp(const PandaJoints& q) {
  return q.cwiseMax(lower_limits()).cwiseMin(upper_limits());
}

}  // namespace nerp::sim
