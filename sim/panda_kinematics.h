#pragma once
// The Franka Panda's kinematics from Franka's published modified-DH (Craig) table: forward
// kinematics of every link frame, the TCP pose, the TCP's geometric Jacobian, and the joint and
// velocity limits. Everything is expressed in the table frame (origin at the centre of the table
// top, z up); the robot's base pose in that frame is configurable (PandaConfig).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace nerp::sim {

inline constexpr int kPandaDof = 7;
// The gripper opens from 0 to this (metres between the finger pads).
inline constexpr double kPandaMaxOpening = 0.08;
// Hand frame -> TCP along the hand's z (metres): the point between the fingertips.
inline constexpr double kPandaTcpOffset = 0.1034;
// Height of the shoulder (the axis of joint 2) above the base, metres: the first link's d in
// Franka's DH table. The arm's reach is measured from here.
inline constexpr double kPandaShoulderHeight = 0.333;
// The link number of the hand in the collision geometry (sim/panda_body.h PandaCapsule::link:
// 0 the base, 1-7 the links, 8 the hand).
inline constexpr int kPandaHandLink = 8;

using PandaJoints = Eigen::Matrix<double, kPandaDof, 1>;    // (7) joint angles, radians
using PandaJacobian = Eigen::Matrix<double, 6, kPandaDof>;  // (6, 7) rows: linear; angular

// The frames forward() returns, in chain order. kJ<i> is the frame of joint i after its rotation
// (Craig's frame i: z along the joint axis, origin on it).
enum class PandaFrame { kBase, kJ1, kJ2, kJ3, kJ4, kJ5, kJ6, kJ7, kFlange, kHand, kTcp };
inline constexpr int kPandaFrameCount = 11;

struct PandaConfig {
  // Robot base frame -> table frame. The default stands the base at the height of the table top
  // (z = 0), 0.1 m behind the -x edge of the default 0.8 m table, facing +x.
  Eigen::Isometry3d base{Eigen::Translation3d(-0.5, 0, 0)};
};

// (11) frames, each frame -> table frame, indexed by PandaFrame.
struct PandaFrames {
  std::array<Eigen::Isometry3d, kPandaFrameCount> frame;
  const Eigen::Isometry3d& operator[](PandaFrame f) const { return frame[static_cast<int>(f)]; }
};

class PandaKinematics {
 public:
  explicit PandaKinematics(const PandaConfig& config = {});

  const PandaConfig& config() const { return config_; }

  // q: (7). All frames of the chain in the table frame.
  PandaFrames forward(const PandaJoints& q) const;
  // TCP frame -> table frame: the point between the fingertips; its z axis is the approach
  // direction (out of the hand), y the direction the fingers close along.
  Eigen::Isometry3d tcp(const PandaJoints& q) const;
  // (6, 7) geometric Jacobian of the TCP in the table frame: rows 0-2 d(position)/dq, rows 3-5
  // the angular velocity per unit joint rate.
  PandaJacobian jacobian(const PandaJoints& q) const;
  // Both from one pass of the chain (what IK iterates on).
  void tcp_and_jacobian(const PandaJoints& q, Eigen::Isometry3d& tcp, PandaJacobian& jac) const;

  // (7) limits from Franka's datasheet, radians and radians per second.
  static const PandaJoints& lower_limits();
  static const PandaJoints& upper_limits();
  static const PandaJoints& velocity_limits();
  // Whether every joint is within [lower - tolerance, upper + tolerance].
  static bool within_limits(const PandaJoints& q, double tolerance = 0);
  static PandaJoints clamp(const PandaJoints& q);

 private:
  PandaConfig config_;
};

}  // namespace nerp::sim
