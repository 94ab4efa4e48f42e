#pragma once
// The Panda executor's tuning constants: thresholds that were measured on the simulated arm and
// its geometry, not experiment settings (those are PandaExecutorParams, configs: panda.*).
// Internal to plan/panda_*.cpp.
namespace nerp::plan::panda {

// Signed arm distance below -kContact is contact: GJK on Bullet's capsules stops within ~5e-5 m,
// and a grasp's fingertips are meant to come within millimetres of the table and the object.
inline constexpr double kContact = 1e-4;
// A held object whose lowest point is this far below the table top went into the table.
inline constexpr double kBelowTable = 0.002;
// Largest joint jump between neighbouring IK points of a straight segment (radians): more means
// the solver switched branches, and the arm would not follow the line.
inline constexpr double kMaxLineJump = 0.25;
// The Panda's reach from the shoulder axis (sim::kPandaShoulderHeight above the base), with
// margin: IK is not tried farther out (an unreachable target costs every restart).
inline constexpr double kReach = 0.95;
// Joint-limit margins (radians) of an IK solution: preferred, and the least accepted (MPPI's
// limit term pushes away from limits within MppiParams::limit_margin, 0.05 by default).
inline constexpr double kGoodLimitMargin = 0.2;
inline constexpr double kMinLimitMargin = 0.06;
// Metres kept between an object's top and the hand's capsules when the fingers reach into it.
inline constexpr double kHandClearance = 0.003;
// Physics of a release or a drop: seconds of settling at 240 Hz.
inline constexpr double kSettleSeconds = 2.0;
inline constexpr double kSettleStep = 1.0 / 240;

}  // namespace nerp::plan::panda
