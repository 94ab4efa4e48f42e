#include "plan/panda_executor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "core/error.h"
#include "sim/panda_body.h"

namespace nerp::plan {

namespace {

using Clock = std::chrono::steady_clock;
using sim::PandaJoints;

// Signed arm distance below -kContact is contact: GJK on Bullet's capsules stops within ~5e-5 m,
// and a grasp's fingertips are meant to come within millimetres of the table and the object.
constexpr double kContact = 1e-4;
// A held object whose lowest point is this far below the table top went into the table.
constexpr double kBelowTable = 0.002;
// Largest joint jump between neighbouring IK points of a straight segment (radians): more means
// the solver switched branches, and the arm would not follow the line.
constexpr double kMaxLineJump = 0.25;
// The Panda's reach from the shoulder axis, with margin: IK is not tried farther out (an
// unreachable target costs every restart).
constexpr double kReach = 0.95;
constexpr double kShoulderHeight = 0.333;
// Joint-limit margins (radians) of an IK solution: preferred, and the least accepted (MPPI's
// limit term pushes away from limits within MppiParams::limit_margin, 0.05 by default).
constexpr double kGoodLimitMargin = 0.2;
constexpr double kMinLimitMargin = 0.06;

PandaJoints home_joints() {
  PandaJoints q;
  q << 0, -std::numbers::pi / 4, 0, -3 * std::numbers::pi / 4, 0, std::numbers::pi / 2,
      std::numbers::pi / 4;
  return q;
}

JointLimits panda_limits() {
  JointLimits l;
  l.lower = sim::PandaKinematics::lower_limits();
  l.upper = sim::PandaKinematics::upper_limits();
  l.velocity = sim::PandaKinematics::velocity_limits();
  return l;
}

Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz) {
  Eigen::Isometry3d p = pose;
  p.translation().z() += dz;
  return p;
}

// The same gripper pose turned half a turn about its approach axis (the hand is symmetric).
Eigen::Isometry3d flipped(const Eigen::Isometry3d& pose) {
  return pose * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
}

// (min(n, P), 3) a random subset of the rows of cloud (P, 3); n <= 0 keeps all.
Mat thinned(const Mat& cloud, int n, Rng& rng) {
  if (n <= 0 || cloud.rows() <= n) return cloud;
  std::vector<Index> idx(static_cast<std::size_t>(cloud.rows()));
  std::iota(idx.begin(), idx.end(), Index{0});
  rng.shuffle(idx);
  Mat out(n, 3);
  for (int i = 0; i < n; ++i) out.row(i) = cloud.row(idx[static_cast<std::size_t>(i)]);
  return out;
}

struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

// Points (3, P) -> the sphere around their bounding box's centre.
Sphere bounding_sphere(const Eigen::Matrix3Xd& p) {
  Sphere s;
  if (p.cols() == 0) return s;
  s.centre = (p.rowwise().minCoeff() + p.rowwise().maxCoeff()) / 2;
  s.radius = (p.colwise() - s.centre).colwise().norm().maxCoeff();
  return s;
}

Eigen::Matrix3Xd to_columns(const Mat& cloud) {  // (P, 3) float -> (3, P) double
  return cloud.cast<double>().transpose();
}

Mat to_rows(const Eigen::Matrix3Xd& p) {  // (3, P) double -> (P, 3) float
  return p.transpose().cast<float>();
}

// An obstacle cloud for the held object's u_xi test.
struct OtherCloud {
  Mat points;  // (P, 3) table frame, thinned
  Sphere sphere;
};

// The held object as the executor knows it: its observed cloud in the TCP frame.
struct HeldCloud {
  Eigen::Matrix3Xd points;                 // (3, P) TCP frame
  Sphere sphere;                           // TCP frame
  std::array<Eigen::Vector3d, 8> corners;  // of its bounding box, TCP frame
};

// cloud (P, 3) the whole observed cloud (bounds), thin (P', 3) the subset for u_xi; table frame.
HeldCloud held_cloud(const Mat& cloud, const Mat& thin, const Eigen::Isometry3d& tcp) {
  HeldCloud h;
  const Eigen::Matrix3Xd all = tcp.inverse() * to_columns(cloud);
  h.points = tcp.inverse() * to_columns(thin);
  h.sphere = bounding_sphere(all);
  const Eigen::Vector3d lo = all.rowwise().minCoeff(), hi = all.rowwise().maxCoeff();
  for (int c = 0; c < 8; ++c)
    h.corners[c] =
        Eigen::Vector3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
  return h;
}

// The MPPI task cost of one motion segment: reach the joint target q* while keeping the arm off
// the scene (Bullet distances on the true world, as a robot's own model of its workspace) and,
// when holding, the held object's cloud off the table and off the other objects' clouds (u_xi).
class SegmentCost : public MppiCost {
 public:
  SegmentCost(const PandaExecutorParams& params, const sim::PandaKinematics& kin,
              const sim::World& world, const PandaJoints& target, double opening, int exclude_id,
              const HeldCloud* held, const std::vector<OtherCloud>* others,
              const PairCollisionModel* model, Rng& rng, PandaStats& stats)
      : p_(params),
        kin_(kin),
        world_(world),
        target_(target),
        opening_(opening),
        held_(held),
        others_(others),
        model_(model),
        rng_(rng),
        stats_(stats) {
    query_.max_distance = std::max(p_.arm_clearance, 1e-3);
    query_.exclude_id = exclude_id;
    query_.include_base = false;
  }

  Eigen::VectorXd evaluate(const MppiBatch& b) override {
    const int K = b.samples, T = b.horizon;
    Eigen::VectorXd cost = Eigen::VectorXd::Zero(K);
    struct PairRef {
      int k;
      Eigen::Isometry3d tcp;
      int other;
      double gap;  // between the bounding spheres, negative when they overlap
    };
    std::vector<PairRef> refs;
    for (int k = 0; k < K; ++k)
      for (int t = 1; t <= T; ++t) {
        const PandaJoints q = b.states.row(static_cast<Index>(k) * (T + 1) + t).transpose();
        cost(k) += p_.goal_weight * (q - target_).squaredNorm();
        const sim::PandaFrames f = kin_.forward(q);
        const sim::PandaGeometry g = sim::PandaBody::geometry(f, opening_);
        const double d = sim::PandaBody::scene_distance(g, world_, query_).distance;
        if (d < p_.arm_clearance)
          cost(k) += p_.clearance_weight * (p_.arm_clearance - d) * (p_.arm_clearance - d);
        if (d < -kContact) cost(k) += p_.contact_cost;
        if (!held_) continue;
        const Eigen::Isometry3d& tcp = f[sim::PandaFrame::kTcp];
        double low = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& c : held_->corners) low = std::min(low, (tcp * c).z());
        if (low < 0) cost(k) += p_.contact_cost;
        if (!model_ || (t != 1 && t % std::max(1, p_.net_time_stride) != 0 && t != T)) continue;
        const Eigen::Vector3d centre = tcp * held_->sphere.centre;
        for (std::size_t j = 0; j < others_->size(); ++j) {
          const Sphere& s = (*others_)[j].sphere;
          const double gap = (centre - s.centre).norm() - held_->sphere.radius - s.radius;
          if (gap <= p_.collision_margin) refs.push_back({k, tcp, static_cast<int>(j), gap});
        }
      }
    // Over the budget: the pairs whose spheres overlap deepest are the likeliest collisions;
    // the rest count as free.
    if (p_.max_net_pairs > 0 && static_cast<int>(refs.size()) > p_.max_net_pairs) {
      std::nth_element(refs.begin(), refs.begin() + p_.max_net_pairs, refs.end(),
                       [](const PairRef& a, const PairRef& b) { return a.gap < b.gap; });
      refs.resize(static_cast<std::size_t>(p_.max_net_pairs));
    }
    if (!refs.empty()) {
      std::vector<CloudPair> pairs;
      pairs.reserve(refs.size());
      for (const PairRef& r : refs)
        pairs.push_back(
            {to_rows(r.tcp * held_->points), (*others_)[static_cast<std::size_t>(r.other)].points});
      const std::vector<float> prob = model_->probabilities(pairs, rng_);
      NERP_CHECK(prob.size() == pairs.size(), "panda: the collision model returned " +
                                                  std::to_string(prob.size()) + " values for " +
                                                  std::to_string(pairs.size()) + " pairs");
      for (std::size_t i = 0; i < refs.size(); ++i)
        if (prob[i] > p_.collision_threshold) cost(refs[i].k) += p_.net_cost;
      stats_.net_pairs += static_cast<std::int64_t>(pairs.size());
    }
    return cost;
  }

 private:
  const PandaExecutorParams& p_;
  const sim::PandaKinematics& kin_;
  const sim::World& world_;
  PandaJoints target_;
  double opening_;
  const HeldCloud* held_;
  const std::vector<OtherCloud>* others_;
  const PairCollisionModel* model_;
  Rng& rng_;
  PandaStats& stats_;
  sim::PandaQuery query_;
};

// Reads every GraspParams field (it has no from_config of its own).
GraspParams grasp_from_config(const Config& s, GraspParams g) {
  g.max_opening = s.get_double("max_opening", g.max_opening, 0.0, sim::kPandaMaxOpening);
  g.finger_width = s.get_double("finger_width", g.finger_width, 0.0, 1.0);
  g.finger_depth = s.get_double("finger_depth", g.finger_depth, 0.0, 1.0);
  g.finger_length = s.get_double("finger_length", g.finger_length, 0.0, 1.0);
  g.margin = s.get_double("margin", g.margin, 0.0, 1.0);
  g.obstacle_margin = s.get_double("obstacle_margin", g.obstacle_margin, 0.0, 1.0);
  g.depth_fraction = s.get_double("depth_fraction", g.depth_fraction, 0.0, 1.0);
  g.table_clearance = s.get_double("table_clearance", g.table_clearance, 0.0, 1.0);
  g.min_grip_depth = s.get_double("min_grip_depth", g.min_grip_depth, 0.0, 1.0);
  g.num_yaws = s.get_int("num_yaws", g.num_yaws, 2, 360);
  g.num_offsets = s.get_int("num_offsets", g.num_offsets, 0, 100);
  g.offset_step = s.get_double("offset_step", g.offset_step, 0.0, 1.0);
  g.palm_width = s.get_double("palm_width", g.palm_width, 0.0, 1.0);
  g.palm_depth = s.get_double("palm_depth", g.palm_depth, 0.0, 1.0);
  g.min_band_points = s.get_int("min_band_points", g.min_band_points, 1, 100000);
  g.centre_weight = s.get_double("centre_weight", g.centre_weight, 0.0, 1e6);
  g.clearance_weight = s.get_double("clearance_weight", g.clearance_weight, 0.0, 1e6);
  g.clearance_cap = s.get_double("clearance_cap", g.clearance_cap, 0.0, 1.0);
  g.rim_grasps = s.get_bool("rim_grasps", g.rim_grasps);
  g.rim_band = s.get_double("rim_band", g.rim_band, 0.0, 1.0);
  g.max_rim_width = s.get_double("max_rim_width", g.max_rim_width, 0.0, 1.0);
  g.rim_grip_depth = s.get_double("rim_grip_depth", g.rim_grip_depth, 0.0, 1.0);
  g.num_rim_rays = s.get_int("num_rim_rays", g.num_rim_rays, 1, 360);
  g.rim_penalty = s.get_double("rim_penalty", g.rim_penalty, 0.0, 1e6);
  return g;
}

sim::IkOptions ik_from_config(const Config& s, sim::IkOptions o) {
  o.max_iterations = s.get_int("max_iterations", o.max_iterations, 1, 100000);
  o.max_restarts = s.get_int("max_restarts", o.max_restarts, 0, 100000);
  o.position_tolerance = s.get_double("position_tolerance", o.position_tolerance, 1e-9, 1.0);
  o.angle_tolerance = s.get_double("angle_tolerance", o.angle_tolerance, 1e-9, 1.0);
  o.orientation_weight = s.get_double("orientation_weight", o.orientation_weight, 0.0, 100.0);
  o.damping_bias = s.get_double("damping_bias", o.damping_bias, 0.0, 1.0);
  o.max_step = s.get_double("max_step", o.max_step, 1e-6, 10.0);
  return o;
}

std::string mm(double metres) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << metres * 1000 << " mm";
  return s.str();
}

}  // namespace

sim::PandaConfig PandaExecutorParams::robot_for(const sim::TableSpec& table) const {
  if (!base_beside_table) return robot;
  // Beside the middle of a long edge, facing the table: the nearest and farthest points of the
  // top are then as close as they can be, so most of it is reachable from above.
  sim::PandaConfig c;
  if (table.size_x >= table.size_y)
    c.base = Eigen::Translation3d(0, -table.half_y() - base_offset, 0) *
             Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  else
    c.base = Eigen::Translation3d(-table.half_x() - base_offset, 0, 0);
  return c;
}

PandaExecutorParams PandaExecutorParams::from_config(const Config& s) {
  PandaExecutorParams p;
  const Config robot = s.section("robot");
  p.base_offset = robot.get_double("base_offset", p.base_offset, 0.0, 2.0);
  if (robot.has("base_x") || robot.has("base_y") || robot.has("base_yaw_deg")) {
    p.base_beside_table = false;
    const double bx = robot.get_double("base_x", p.robot.base.translation().x(), -10.0, 10.0);
    const double by = robot.get_double("base_y", p.robot.base.translation().y(), -10.0, 10.0);
    const double yaw = robot.get_double("base_yaw_deg", 0.0, -360.0, 360.0);
    p.robot.base = Eigen::Translation3d(bx, by, 0) *
                   Eigen::AngleAxisd(yaw * std::numbers::pi / 180, Eigen::Vector3d::UnitZ());
  }
  p.ik = ik_from_config(s.section("ik"), p.ik);
  p.grasp = grasp_from_config(s.section("grasp"), p.grasp);
  p.mppi = MppiParams::from_config(s.section("mppi"), sim::kPandaDof);
  p.approach_height = s.get_double("approach_height", p.approach_height, 0.0, 1.0);
  p.lift_height = s.get_double("lift_height", p.lift_height, 0.0, 1.0);
  p.waypoint_tolerance = s.get_double("waypoint_tolerance", p.waypoint_tolerance, 1e-5, 0.1);
  p.max_control_steps = s.get_int("max_control_steps", p.max_control_steps, 1, 100000);
  p.arm_clearance = s.get_double("arm_clearance", p.arm_clearance, 0.0, 0.2);
  p.grasp_contact_depth = s.get_double("grasp_contact_depth", p.grasp_contact_depth, 0.0, 0.05);
  p.collision_threshold = s.get_double("collision_threshold", p.collision_threshold, 0.0, 1.0);
  p.collision_margin = s.get_double("collision_margin", p.collision_margin, 0.0, 1.0);
  p.max_placements = s.get_int("max_placements", p.max_placements, 1, 4096);
  p.record_frames = s.get_bool("record_frames", p.record_frames);
  p.goal_weight = s.get_double("goal_weight", p.goal_weight, 0.0, 1e9);
  p.clearance_weight = s.get_double("clearance_weight", p.clearance_weight, 0.0, 1e12);
  p.contact_cost = s.get_double("contact_cost", p.contact_cost, 0.0, 1e12);
  p.net_cost = s.get_double("net_cost", p.net_cost, 0.0, 1e12);
  p.net_time_stride = s.get_int("net_time_stride", p.net_time_stride, 1, 1000);
  p.max_net_pairs = s.get_int("max_net_pairs", p.max_net_pairs, 0, 1 << 20);
  p.cloud_points = s.get_int("cloud_points", p.cloud_points, 0, 1 << 20);
  p.finish_joint_tolerance =
      s.get_double("finish_joint_tolerance", p.finish_joint_tolerance, 1e-4, 1.0);
  p.line_step = s.get_double("line_step", p.line_step, 1e-4, 0.1);
  p.settle_drop = s.get_double("settle_drop", p.settle_drop, 0.0, 0.5);
  p.max_rest_height = s.get_double("max_rest_height", p.max_rest_height, 0.0, 1.0);
  p.ik.validate();
  p.grasp.validate();
  return p;
}

struct PandaExecutor::Impl {
  PandaExecutorParams params;
  const PairCollisionModel* collision = nullptr;
  PandaJoints q = home_joints();
  sim::PandaConfig robot;
  std::vector<PandaFrame> frames;
  PandaStats stats;
  Rng own_rng{0x9a9da};
  // Metres from the fingertips up to the lowest point of the hand's own capsules, less a
  // clearance: how deep into an object the fingers can go before the hand touches its top.
  double finger_reach = 0;
};

namespace {

double finger_reach() {
  const sim::PandaKinematics kin;
  const sim::PandaFrames f = kin.forward(home_joints());
  const Eigen::Isometry3d& tcp = f[sim::PandaFrame::kTcp];
  const Eigen::Vector3d approach = tcp.linear().col(2);
  const sim::PandaGeometry g = sim::PandaBody::geometry(f, sim::kPandaMaxOpening);
  double reach = std::numeric_limits<double>::infinity();
  for (const sim::PandaCapsule& c : g.capsules)
    if (c.link == 8)
      for (const Eigen::Vector3d& end : {c.a, c.b})
        reach = std::min(reach, (tcp.translation() - end).dot(approach) - c.radius);
  constexpr double kHandClearance = 0.003;
  return std::max(0.0, reach - kHandClearance);
}

}  // namespace

namespace {

// What one execute() knows and does; the motions below fail by returning a message.
class Run {
 public:
  Run(const PandaExecutorParams& p, const PairCollisionModel* model, sim::World& world,
      const sim::PandaConfig& robot, PandaJoints& q, std::vector<PandaFrame>& frames,
      PandaStats& stats, Rng& rng)
      : p_(p),
        model_(model),
        world_(world),
        kin_(robot),
        ik_(kin_, p.ik),
        ik_seed_only_(kin_, seed_only(p.ik)),
        q_(q),
        frames_(frames),
        stats_(stats),
        rng_(rng),
        limits_(panda_limits()) {}

  const sim::PandaKinematics& kinematics() const { return kin_; }
  const sim::PandaIk& ik() const { return ik_; }
  PandaJoints& q() { return q_; }
  double opening = sim::kPandaMaxOpening;
  int held = 0;     // World id
  int grasped = 0;  // World id of the object being grasped (grasp_contact_depth applies), 0: none
  Eigen::Isometry3d held_in_tcp = Eigen::Isometry3d::Identity();     // object -> TCP frame
  Eigen::Isometry3d last_free_held = Eigen::Isometry3d::Identity();  // last contact-free pose
  // The held object's lowest bound where it rested when grasped: World::bounds of a compound or
  // curved shape reach a little below its true lowest point, so lower than this is the table.
  double held_rest_low = 0;

  // Signed distance of the arm at q to the world (exclude_id left out, the table included).
  sim::PandaDistance arm_distance(const PandaJoints& q, double open, int exclude_id,
                                  double max_distance = 0.05) const {
    sim::PandaQuery query;
    query.max_distance = max_distance;
    query.exclude_id = exclude_id;
    query.include_base = false;
    return sim::PandaBody::scene_distance(sim::PandaBody::geometry(kin_.forward(q), open), world_,
                                          query);
  }

  // The arm's contact at q (exclude_id left out), or nullopt when there is none: penetration
  // deeper than kContact, except up to grasp_contact_depth into the object being grasped.
  std::optional<sim::PandaDistance> contact(const PandaJoints& q, double open,
                                            int exclude_id) const {
    const sim::PandaDistance d = arm_distance(q, open, exclude_id);
    if (d.distance >= -kContact) return std::nullopt;
    if (grasped == 0 || d.object != grasped || d.distance < -p_.grasp_contact_depth) return d;
    // The nearest contact is the grasped object within its tolerance: any other?
    const sim::PandaDistance rest = arm_distance(q, open, grasped);
    if (rest.distance >= -kContact) return std::nullopt;
    return rest;
  }

  // Whether a TCP pose is worth IK at all (farther than the arm's reach from the shoulder).
  bool within_reach(const Eigen::Isometry3d& tcp) const {
    const Eigen::Vector3d shoulder = kin_.config().base * Eigen::Vector3d(0, 0, kShoulderHeight);
    return (tcp.translation() - shoulder).norm() <= kReach;
  }

  // IK for a waypoint, preferring well-conditioned solutions: first from the home posture turned
  // towards the target and from `seed`, accepted when every joint keeps kGoodLimitMargin from its
  // limits; then PandaIk's random restarts, whose solutions may be contorted (a folded elbow,
  // J1 near its stop) and leave no room for the straight segments or for MPPI's limit term.
  std::optional<PandaJoints> solve(const Eigen::Isometry3d& tcp, const PandaJoints& seed) {
    if (!within_reach(tcp)) return std::nullopt;
    const Eigen::Vector3d local = kin_.config().base.inverse() * tcp.translation();
    PandaJoints aimed = home_joints();
    aimed(0) = std::atan2(local.y(), local.x());
    for (const PandaJoints& start : {aimed, seed}) {
      const sim::IkResult r = ik_seed_only_.solve(tcp, start, rng_);
      if (r.success && limit_margin(r.q) >= kGoodLimitMargin) return r.q;
    }
    const sim::IkResult r = ik_.solve(tcp, seed, rng_);
    if (!r.success || limit_margin(r.q) < kMinLimitMargin) return std::nullopt;
    return r.q;
  }

  // Radians from q (7) to the nearest joint limit.
  static double limit_margin(const PandaJoints& q) {
    return std::min((q - sim::PandaKinematics::lower_limits()).minCoeff(),
                    (sim::PandaKinematics::upper_limits() - q).minCoeff());
  }

  // IK points every line_step along the straight TCP line from -> to (same orientation), each
  // seeded from the one before, ending exactly at `to`; empty when a point has no solution near
  // its neighbour or the arm (at `open`, `exclude_id` left out) touches the scene there.
  std::vector<PandaJoints> line(const PandaJoints& start, const Eigen::Isometry3d& from,
                                const Eigen::Isometry3d& to, double open, int exclude_id) {
    const double length = (to.translation() - from.translation()).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / p_.line_step)));
    std::vector<PandaJoints> out;
    PandaJoints q = start;
    for (int i = 1; i <= n; ++i) {
      Eigen::Isometry3d pose = to;
      pose.translation() = from.translation() + (to.translation() - from.translation()) * i / n;
      const std::optional<PandaJoints> next = track(q, pose);
      if (!next || (*next - q).cwiseAbs().maxCoeff() > kMaxLineJump) return {};
      if (contact(*next, open, exclude_id)) return {};
      q = *next;
      out.push_back(q);
    }
    return out;
  }

  // Resolved-rate tracking of a nearby TCP pose from q: damped least squares with a fixed
  // damping, so that near a singularity the joints move little instead of jumping to another
  // branch (PandaIk's error-scaled damping vanishes as the error does, which made 1 cm steps
  // jump by up to 0.65 rad). nullopt when it does not converge.
  std::optional<PandaJoints> track(PandaJoints q, const Eigen::Isometry3d& target) const {
    constexpr double kDamping = 0.02, kMaxStep = 0.05;
    constexpr int kIterations = 50;
    const sim::IkOptions& o = ik_.options();
    Eigen::Isometry3d tcp;
    sim::PandaJacobian jac;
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
      q = sim::PandaKinematics::clamp(q + dq);
    }
    return std::nullopt;
  }

  // Applies a new joint state: moves the held object with the hand, records a frame, and checks
  // the true world. Returns a failure message ("" when nothing touched).
  std::string apply(const PandaJoints& q) {
    q_ = q;
    Eigen::Isometry3d held_pose = Eigen::Isometry3d::Identity();
    if (held) {
      held_pose = kin_.tcp(q) * held_in_tcp;
      world_.set_pose(held, held_pose);
    }
    record();
    if (const std::optional<sim::PandaDistance> d = contact(q, opening, held))
      return "the arm touched " +
             (d->object == 0 ? std::string("the table")
                             : "object " + std::to_string(d->object - 1)) +
             " (" + mm(-d->distance) + " deep)";
    if (held) {
      if (const auto hit = world_.colliding_with(held); !hit.empty())
        return "the held object hit object " + std::to_string(hit.front() - 1);
      if (world_.bounds(held).first.z() < std::min(0.0, held_rest_low) - kBelowTable)
        return "the held object hit the table";
      last_free_held = held_pose;
    }
    return "";
  }

  void record() {
    if (!p_.record_frames) return;
    PandaFrame f;
    f.q = q_;
    f.opening = opening;
    f.held_world_id = held;
    if (held) f.held_pose = world_.pose(held);
    frames_.push_back(f);
  }

  // Joint interpolation from the current state to q at the velocity limits, every step checked.
  std::string interpolate_to(const PandaJoints& target) {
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

  std::string follow(const std::vector<PandaJoints>& path) {
    for (const PandaJoints& q : path)
      if (std::string why = interpolate_to(q); !why.empty()) return why;
    return "";
  }

  // MPPI from the current state to the joint target q* (held object and others when carrying).
  // Returns "" on arrival, else a message; timeout is set when it ran out of steps.
  std::string mppi_to(const PandaJoints& target, const HeldCloud* held_cloud,
                      const std::vector<OtherCloud>* others, bool& timeout) {
    timeout = false;
    SegmentCost cost(p_, kin_, world_, target, opening, held, held_cloud, others, model_, rng_,
                     stats_);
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

 private:
  const PandaExecutorParams& p_;
  const PairCollisionModel* model_;
  sim::World& world_;
  sim::PandaKinematics kin_;
  static sim::IkOptions seed_only(sim::IkOptions o) {
    o.max_restarts = 0;
    return o;
  }

  sim::PandaIk ik_, ik_seed_only_;
  PandaJoints& q_;
  std::vector<PandaFrame>& frames_;
  PandaStats& stats_;
  Rng& rng_;
  JointLimits limits_;
};

// A grasp the arm can carry out: the joint states of its waypoints and straight segments.
struct GraspPlan {
  GraspCandidate grasp;
  Eigen::Isometry3d tcp;          // grasp TCP pose (possibly turned by pi)
  PandaJoints pre;                // at approach_height above
  std::vector<PandaJoints> down;  // pre -> grasp, ends at the grasp
  std::vector<PandaJoints> up;    // grasp -> lift
};

// Why waypoints were rejected, for the "no ik" message.
struct Tally {
  int unreachable = 0, crowded = 0, bent = 0;
  bool reachable(const std::optional<PandaJoints>& q) { return q || (++unreachable, false); }
  bool clear(bool ok) { return ok || (++crowded, false); }
  bool straight(bool ok) { return ok || (++bent, false); }
  std::string summary() const {
    return std::to_string(unreachable) + " without IK, " + std::to_string(crowded) +
           " within arm_clearance, " + std::to_string(bent) + " without a straight segment";
  }
};

struct PlacePlan {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // object translation (z = 0)
  PandaJoints pre;                                  // above the place pose
  std::vector<PandaJoints> down;                    // pre -> place
};

}  // namespace

PandaExecutor::PandaExecutor(const PandaExecutorParams& params, const PairCollisionModel* collision)
    : impl_(std::make_unique<Impl>()) {
  params.ik.validate();
  params.grasp.validate();
  params.mppi.validate(sim::kPandaDof);
  impl_->params = params;
  impl_->collision = collision;
  impl_->robot = params.robot;
  impl_->finger_reach = finger_reach();
}

PandaExecutor::~PandaExecutor() = default;

ExecutionResult PandaExecutor::execute(sim::World& world, const ExecutionRequest& request) {
  Impl& m = *impl_;
  const PandaExecutorParams& p = m.params;
  const int id = request.world_id;
  NERP_CHECK(world.contains(id), "panda: no object with World id " + std::to_string(id));
  NERP_CHECK(request.perceived,
             "panda: the request has no perceived view (the grasp needs the "
             "observed cloud)");
  const Perceived& per = *request.perceived;
  NERP_CHECK(request.node >= 0 && request.node < static_cast<int>(per.clouds.size()),
             "panda: request.node " + std::to_string(request.node) + " is not a perceived node (" +
                 std::to_string(per.clouds.size()) + " nodes)");
  Rng& rng = request.rng ? *request.rng : m.own_rng;
  Rng net_rng = rng.split("panda-net");
  m.frames.clear();
  m.robot = p.robot_for(world.table());
  Run run(p, m.collision, world, m.robot, m.q, m.frames, m.stats, rng);
  run.grasped = id;
  const Eigen::Isometry3d before = world.pose(id);

  ExecutionResult res;
  auto fail = [&](FailureMode mode, const std::string& why) {
    res.ok = false;
    res.mode = mode;
    res.failure = why;
    return res;
  };
  // A new scene may have put an object where the last execute left the arm.
  if (run.arm_distance(m.q, run.opening, 0).distance < -kContact) m.q = home_joints();
  run.record();

  // The clouds: the object's, the others' (nodes and unmatched segments) for grasping, thinned
  // copies with bounding spheres for u_xi.
  const std::size_t node = static_cast<std::size_t>(request.node);
  const Mat& object_cloud = per.clouds[node];
  NERP_CHECK(object_cloud.rows() > 0, "panda: node " + std::to_string(node) + " has no points");
  std::vector<Mat> others;
  for (std::size_t j = 0; j < per.clouds.size(); ++j)
    if (j != node && per.clouds[j].rows() > 0) others.push_back(per.clouds[j]);
  for (const int c : per.alignment.unmatched_current)
    if (c >= 0 && c < static_cast<int>(per.current_segments.size()) &&
        per.current_segments[static_cast<std::size_t>(c)].size() > 0)
      others.push_back(per.current_segments[static_cast<std::size_t>(c)].points);
  const int points = p.cloud_points > 0                               ? p.cloud_points
                     : m.collision && m.collision->input_points() > 0 ? m.collision->input_points()
                                                                      : 0;
  std::vector<OtherCloud> other_clouds;
  for (const Mat& o : others) {
    OtherCloud oc;
    oc.points = thinned(o, points, net_rng);
    oc.sphere = bounding_sphere(to_columns(o));
    other_clouds.push_back(std::move(oc));
  }

  // 1. A reachable grasp: candidates in rank order, each also turned by pi. The fingers reach
  // into the object only as far as the hand body allows.
  GraspParams grasp_params = p.grasp;
  grasp_params.finger_length = std::min(grasp_params.finger_length, m.finger_reach);
  const GraspResult grasps = plan_grasps(object_cloud, others, world.table(), grasp_params);
  if (grasps.empty()) return fail(FailureMode::kNoGrasp, grasps.summary());

  // 2. The placements to try: the planner's placement points by cost, else the planned delta.
  // The object goes back to the height it came from.
  std::vector<Eigen::Vector3d> shifts;  // object translations, z = 0
  if (request.decision && request.decision->placement_points.rows() > 0) {
    const Mat& pts = request.decision->placement_points;    // (M, 3)
    const RowVec& cost = request.decision->placement_cost;  // (M)
    std::vector<Index> order(static_cast<std::size_t>(pts.rows()));
    std::iota(order.begin(), order.end(), Index{0});
    if (cost.size() == pts.rows())
      std::stable_sort(order.begin(), order.end(),
                       [&](Index a, Index b) { return cost(a) < cost(b); });
    const Eigen::Vector3d centroid =
        per.graph.nodes.block<1, 3>(request.node, 0).transpose().cast<double>();
    for (const Index i : order) {
      if (static_cast<int>(shifts.size()) >= p.max_placements) break;
      Eigen::Vector3d s = pts.row(i).transpose().cast<double>() - centroid;
      s.z() = 0;
      shifts.push_back(s);
    }
  } else {
    shifts.push_back(Eigen::Vector3d(request.delta.x(), request.delta.y(), 0));
  }
  // u_xi on the object's cloud moved by each shift against the others' (1 = free); the same for
  // every grasp, so computed once, when first needed.
  std::vector<int> free_at(shifts.size(), -1);
  auto placement_free = [&](std::size_t i) {
    if (free_at[i] >= 0) return free_at[i] == 1;
    free_at[i] = 1;
    if (!m.collision) return true;
    Eigen::Matrix3Xd moved = to_columns(thinned(object_cloud, points, net_rng));
    moved.colwise() += shifts[i];
    Sphere ms = bounding_sphere(to_columns(object_cloud));
    ms.centre += shifts[i];
    std::vector<CloudPair> pairs;
    for (const OtherCloud& o : other_clouds)
      if ((ms.centre - o.sphere.centre).norm() <= ms.radius + o.sphere.radius + p.collision_margin)
        pairs.push_back({to_rows(moved), o.points});
    if (pairs.empty()) return true;
    const std::vector<float> prob = m.collision->probabilities(pairs, net_rng);
    m.stats.net_pairs += static_cast<std::int64_t>(pairs.size());
    if (std::any_of(prob.begin(), prob.end(), [&](float x) { return x > p.collision_threshold; }))
      free_at[i] = 0;
    return free_at[i] == 1;
  };

  // 3. A grasp and a placement that are both reachable without contact: grasp candidates in
  // rank order (each also turned by pi), for each the placements in order; at most
  // kMaxGraspPlans reachable grasps are tried for a placement.
  constexpr int kMaxGraspPlans = 3;
  int reachable_grasps = 0;
  Tally grasp_tally, place_tally;
  std::optional<GraspPlan> chosen;
  PlacePlan place;
  for (const GraspCandidate& g : grasps.candidates) {
    for (const Eigen::Isometry3d& tcp : {g.tcp_pose(), flipped(g.tcp_pose())}) {
      if (chosen || reachable_grasps >= kMaxGraspPlans) break;
      const Eigen::Isometry3d pre_pose = raised(tcp, p.approach_height);
      const std::optional<PandaJoints> pre = run.solve(pre_pose, m.q);
      if (!grasp_tally.reachable(pre)) continue;
      if (!grasp_tally.clear(run.arm_distance(*pre, g.opening, 0).distance > p.arm_clearance))
        continue;
      GraspPlan gp{g, tcp, *pre, run.line(*pre, pre_pose, tcp, g.opening, 0), {}};
      if (!grasp_tally.straight(!gp.down.empty())) continue;
      // Holding the object: its own contact with the fingers is no longer a collision.
      gp.up = run.line(gp.down.back(), tcp, raised(tcp, p.lift_height), g.object_width, id);
      if (!grasp_tally.straight(!gp.up.empty())) continue;
      ++reachable_grasps;
      // The hand keeps its grip: the place pose is this grasp's pose moved with the object.
      for (std::size_t i = 0; i < shifts.size() && !chosen; ++i) {
        if (!placement_free(i)) continue;
        const Eigen::Isometry3d place_pose = Eigen::Translation3d(shifts[i]) * tcp;
        const Eigen::Isometry3d place_pre = raised(place_pose, p.approach_height);
        const std::optional<PandaJoints> q_pre = run.solve(place_pre, gp.up.back());
        if (!place_tally.reachable(q_pre)) continue;
        if (!place_tally.clear(run.arm_distance(*q_pre, g.object_width, id).distance >
                               p.arm_clearance))
          continue;
        std::vector<PandaJoints> down = run.line(*q_pre, place_pre, place_pose, g.object_width, id);
        if (!place_tally.straight(!down.empty())) continue;
        place = PlacePlan{shifts[i], *q_pre, std::move(down)};
        chosen = std::move(gp);
      }
    }
    if (chosen || reachable_grasps >= kMaxGraspPlans) break;
  }
  if (reachable_grasps == 0)
    return fail(FailureMode::kNoIk, "none of " + std::to_string(grasps.candidates.size()) +
                                        " grasp(s) has a reachable, collision-free approach (" +
                                        grasp_tally.summary() + ")");
  if (!chosen) {
    const auto blocked = std::count(free_at.begin(), free_at.end(), 0);
    return fail(FailureMode::kNoIk, "none of " + std::to_string(shifts.size()) +
                                        " placement(s) is free " + "and reachable for " +
                                        std::to_string(reachable_grasps) + " reachable grasp(s) (" +
                                        std::to_string(blocked) + " blocked by u_xi; " +
                                        place_tally.summary() + ")");
  }
  const GraspPlan& gp = *chosen;

  // The object came to rest (or was left) somewhere: judge it like the teleport executor, and
  // undo a placement that ended inside or on another object or off the table.
  auto judge = [&](FailureMode mode) -> std::string {
    if (const auto hit = world.colliding_with(id); !hit.empty()) {
      world.set_pose(id, before);
      return "interpenetrates object " + std::to_string(hit.front() - 1);
    }
    if (!world.on_table(id)) {
      world.set_pose(id, before);
      return "off the table";
    }
    if (world.bounds(id).first.z() > p.max_rest_height) {
      for (const int other : world.ids())
        if (other != id && world.distance(id, other, 0.01) < 0.002) {
          world.set_pose(id, before);
          return "rests on object " + std::to_string(other - 1);
        }
      if (mode == FailureMode::kPlacement) {
        world.set_pose(id, before);
        return "rests above the table";
      }
    }
    return "";
  };
  // A failure while holding: the object drops from its last contact-free pose.
  auto drop = [&](FailureMode mode, const std::string& why) {
    if (run.held) {
      world.set_pose(id, run.last_free_held);
      run.held = 0;
      run.opening = gp.grasp.opening;
      world.settle(id, sim::SettleParams{0.0, 2.0, 1.0 / 240});
      run.record();
      if (const std::string bad = judge(mode); !bad.empty())
        return fail(mode, why + "; the dropped object " + bad + " (put back)");
      return fail(mode, why + "; the object dropped");
    }
    return fail(mode, why);
  };
  auto motion_mode = [](bool timeout) {
    return timeout ? FailureMode::kTimeout : FailureMode::kCollision;
  };

  // 3. Approach, descend, close, lift.
  run.opening = gp.grasp.opening;
  bool timeout = false;
  if (std::string why = run.mppi_to(gp.pre, nullptr, nullptr, timeout); !why.empty())
    return fail(motion_mode(timeout), why);
  if (std::string why = run.follow(gp.down); !why.empty())
    return fail(FailureMode::kCollision, why);
  run.opening = std::max(0.0, std::min(gp.grasp.object_width, sim::kPandaMaxOpening));
  run.held = id;
  run.held_in_tcp = run.kinematics().tcp(m.q).inverse() * world.pose(id);
  run.last_free_held = world.pose(id);
  run.held_rest_low = world.bounds(id).first.z();
  run.record();
  if (std::string why = run.follow(gp.up); !why.empty()) return drop(FailureMode::kCollision, why);

  // 4. Carry to above the place, lower, release, retreat.
  const HeldCloud held = held_cloud(object_cloud, thinned(object_cloud, points, net_rng),
                                    run.kinematics().tcp(gp.down.back()));
  if (std::string why = run.mppi_to(place.pre, &held, &other_clouds, timeout); !why.empty())
    return drop(motion_mode(timeout), why);
  if (std::string why = run.follow(place.down); !why.empty())
    return drop(FailureMode::kCollision, why);
  run.held = 0;
  run.opening = gp.grasp.opening;
  world.settle(id, sim::SettleParams{p.settle_drop, 2.0, 1.0 / 240});
  run.record();
  std::vector<PandaJoints> back(place.down.rbegin() + 1, place.down.rend());
  back.push_back(place.pre);
  const std::string retreat = run.follow(back);
  if (const std::string bad = judge(FailureMode::kPlacement); !bad.empty())
    return fail(FailureMode::kPlacement, bad);
  if (!retreat.empty()) return fail(FailureMode::kCollision, "retreating: " + retreat);
  res.ok = true;
  return res;
}

const sim::PandaJoints& PandaExecutor::joints() const {
  return impl_->q;
}
const sim::PandaConfig& PandaExecutor::robot() const {
  return impl_->robot;
}
const std::vector<PandaFrame>& PandaExecutor::frames() const {
  return impl_->frames;
}
const PandaStats& PandaExecutor::stats() const {
  return impl_->stats;
}

}  // namespace nerp::plan
