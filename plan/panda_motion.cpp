#include "plan/panda_motion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "plan/panda_segment_cost.h"
#include "plan/panda_tuning.h"

namespace nerp::plan::panda {
namespace {

using Clock = std::chrono::steady_clock;
using sim::PandaJoints;

JointLimits panda_limits() {
  JointLimits l;
  l.lower = sim::PandaKinematics::lower_limits();
  l.upper = sim::PandaKinematics::upper_limits();
  l.velocity = sim::PandaKinematics::velocity_limits();
  return l;
}

std::string mm(double metres) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << metres * 1000 << " mm";
  return s.str();
}

}  // namespace

PandaJoints home_joints() {
  PandaJoints q;
  q << 0, -std::numbers::pi / 4, 0, -3 * std::numbers::pi / 4, 0, std::numbers::pi / 2,
      std::numbers::pi / 4;
  return q;
}

PandaMotion::PandaMotion(const PandaExecutorParams& p, const PairCollisionModel* model,
                         sim::World& world, const sim::PandaConfig& robot, PandaJoints& q,
                         std::vector<PandaFrame>& frames, PandaStats& stats, Rng& rng)
    : p_(p),
      model_(model),
      world_(world),
      kin_(robot),
      ik_(kin_, p.ik),
      ik_seed_only_(kin_, without_restarts(p.ik)),
      q_(q),
      frames_(frames),
      stats_(stats),
      rng_(rng),
      limits_(panda_limits()) {}

sim::PandaDistance PandaMotion::arm_distance(const PandaJoints& q, double open, int exclude_id,
                                             double max_distance) const {
  sim::PandaQuery query;
  query.max_distance = max_distance;
  query.exclude_id = exclude_id;
  query.include_base = false;
  return sim::PandaBody::scene_distance(sim::PandaBody::geometry(kin_.forward(q), open), world_,
                                        query);
}

std::optional<sim::PandaDistance> PandaMotion::contact(const PandaJoints& q, double open,
                                                       int exclude_id) const {
  const sim::PandaDistance d = arm_distance(q, open, exclude_id);
  if (d.distance >= -kContact) return std::nullopt;
  if (grasped == 0 || d.object != grasped || d.distance < -p_.grasp_contact_depth) return d;
  // The nearest contact is the grasped object within its tolerance: any other?
  const sim::PandaDistance rest = arm_distance(q, open, grasped);
  if (rest.distance >= -kContact) return std::nullopt;
  return rest;
}

namespace {

bool within_reach(const sim::PandaKinematics& kin, const Eigen::Isometry3d& tcp) {
  const Eigen::Vector3d shoulder =
      kin.config().base * Eigen::Vector3d(0, 0, sim::kPandaShoulderHeight);
  return (tcp.translation() - shoulder).norm() <= kReach;
}

double limit_margin(const PandaJoints& q) {  // radians to the nearest limit
  return std::min((q - sim::PandaKinematics::lower_limits()).minCoeff(),
                  (sim::PandaKinematics::upper_limits() - q).minCoeff());
}

}  // namespace

sim::IkOptions without_restarts(sim::IkOptions o) {
  o.max_restarts = 0;
  return o;
}

namespace {

PandaJoints aimed_at(const sim::PandaKinematics& kin, const Eigen::Isometry3d& tcp) {
  const Eigen::Vector3d local = kin.config().base.inverse() * tcp.translation();
  PandaJoints aimed = home_joints();
  aimed(0) = std::atan2(local.y(), local.x());
  return aimed;
}

}  // namespace

bool reachable_directly(const sim::PandaKinematics& kin, const sim::PandaIk& seed_only,
                        const Eigen::Isometry3d& tcp, Rng& rng) {
  if (!within_reach(kin, tcp)) return false;
  const sim::IkResult r = seed_only.solve(tcp, aimed_at(kin, tcp), rng);
  return r.success && limit_margin(r.q) >= kGoodLimitMargin;
}

std::optional<PandaJoints> solve_waypoint(const sim::PandaKinematics& kin, const sim::PandaIk& ik,
                                          const sim::PandaIk& seed_only,
                                          const Eigen::Isometry3d& tcp, const PandaJoints& seed,
                                          Rng& rng) {
  if (!within_reach(kin, tcp)) return std::nullopt;
  for (const PandaJoints& start : {aimed_at(kin, tcp), seed}) {
    const sim::IkResult r = seed_only.solve(tcp, start, rng);
    if (r.success && limit_margin(r.q) >= kGoodLimitMargin) return r.q;
  }
  const sim::IkResult r = ik.solve(tcp, seed, rng);
  if (!r.success || limit_margin(r.q) < kMinLimitMargin) return std::nullopt;
  return r.q;
}

std::optional<PandaJoints> PandaMotion::solve(const Eigen::Isometry3d& tcp,
                                              const PandaJoints& seed) {
  return solve_waypoint(kin_, ik_, ik_seed_only_, tcp, seed, rng_);
}

std::vector<PandaJoints> PandaMotion::line(const PandaJoints& start, const Eigen::Isometry3d& from,
                                           const Eigen::Isometry3d& to, double open,
                                           int exclude_id) {
  const double length = (to.translation() - from.translation()).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / p_.line_step)));
  std::vector<PandaJoints> out;
  PandaJoints q = start;
  for (int i = 1; i <= n; ++i) {
    Eigen::Isometry3d pose = to;
    pose.translation() = from.translation() + (to.translation() - from.translation()) * i / n;
    const std::optional<PandaJoints> next = ik_.track(q, pose);
    if (!next || (*next - q).cwiseAbs().maxCoeff() > kMaxLineJump) return {};
    if (contact(*next, open, exclude_id)) return {};
    q = *next;
    out.push_back(q);
  }
  return out;
}

std::string PandaMotion::apply(const PandaJoints& q) {
  q_ = q;
  held_hit = false;
  Eigen::Isometry3d held_pose = Eigen::Isometry3d::Identity();
  if (held) {
    const Eigen::Isometry3d in_hand = kin_.tcp(q) * held_in_tcp;
    held_pose = grip ? grip->move(kin_.tcp(q), p_.mppi.dt) : in_hand;
    world_.set_pose(held, held_pose);
    // Slip where the fingers hold it (the TCP's point of the object), not at the object's
    // origin, which a turn about the fingers' axis moves too.
    const Eigen::Vector3d grasped = held_in_tcp.inverse().translation();
    const double slip = (held_pose * grasped - in_hand * grasped).norm();
    if (grip && slip > p_.max_slip) {
      record();
      slipped = true;
      return "the object slipped from the fingers (" + mm(slip) + " in the hand)";
    }
  }
  record();
  if (const std::optional<sim::PandaDistance> d = contact(q, opening, held))
    return "the arm touched " +
           (d->object == 0 ? std::string("the table") : "object " + std::to_string(d->object - 1)) +
           " (" + mm(-d->distance) + " deep)";
  if (held) {
    if (const auto hit = world_.colliding_with(held); !hit.empty()) {
      held_hit = true;
      return "the held object hit object " + std::to_string(hit.front() - 1);
    }
    if (world_.bounds(held).first.z() < std::min(0.0, held_rest_low) - kBelowTable) {
      held_hit = true;
      return "the held object hit the table";
    }
    last_free_held = held_pose;
  }
  return "";
}

void PandaMotion::record() {
  if (!p_.record_frames) return;
  PandaFrame f;
  f.q = q_;
  f.opening = opening;
  f.held_world_id = held;
  if (held) f.held_pose = world_.pose(held);
  frames_.push_back(f);
}

std::string PandaMotion::interpolate_to(const PandaJoints& target) {
  const double dt = p_.mppi.dt;
  const PandaJoints start = q_;
  const PandaJoints per_step = sim::PandaKinematics::velocity_limits() * dt;
  const double steps = ((target - start).cwiseAbs().array() / per_step.array()).maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(steps)));
  for (int i = 1; i <= n; ++i) {
    stats_.line_steps += 1;
    if (std::string why = apply(start + (target - start) * (static_cast<double>(i) / n));
        !why.empty())
      return why;
  }
  return "";
}

std::string PandaMotion::follow(const std::vector<PandaJoints>& path) {
  for (followed = 0; followed < path.size(); ++followed)
    if (std::string why = interpolate_to(path[followed]); !why.empty()) return why;
  return "";
}

std::string PandaMotion::mppi_to(const PandaJoints& target, const HeldCloud* held_cloud,
                                 const std::vector<OtherCloud>* others, bool& timeout) {
  timeout = false;
  SegmentCost cost(p_, kin_, world_, target, opening, held, held_cloud, others, model_, rng_,
                   stats_.net_pairs);
  Mppi mppi(p_.mppi, limits_, cost);
  const Eigen::Vector3d goal = kin_.tcp(target).translation();
  for (int step = 0; step < p_.max_control_steps; ++step) {
    const double joint_error = (q_ - target).cwiseAbs().maxCoeff();
    const double tcp_error = (kin_.tcp(q_).translation() - goal).norm();
    // Close enough: the exact IK solution (the start of the next straight segment) is a short
    // joint interpolation away.
    if (joint_error < p_.finish_joint_tolerance ||
        (tcp_error < p_.waypoint_tolerance && joint_error < 4 * p_.finish_joint_tolerance))
      return interpolate_to(target);
    const auto t0 = Clock::now();
    const Eigen::VectorXd u = mppi.step(q_, rng_);
    stats_.mppi_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    stats_.control_steps += 1;
    const PandaJoints next = sim::PandaKinematics::clamp(q_ + u * p_.mppi.dt);
    if (std::string why = apply(next); !why.empty()) return why;
  }
  timeout = true;
  std::ostringstream s;
  s << "MPPI did not reach the waypoint in " << p_.max_control_steps << " control steps (TCP "
    << mm((kin_.tcp(q_).translation() - goal).norm()) << " away)";
  return s.str();
}

}  // namespace nerp::plan::panda
