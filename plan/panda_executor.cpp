#include "plan/panda_executor.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

#include "core/error.h"
#include "plan/panda_clouds.h"
#include "plan/panda_feasibility.h"
#include "plan/panda_plans.h"
#include "plan/panda_tuning.h"
#include "plan/placement_check.h"
#include "sim/panda_body.h"

namespace nerp::plan {

namespace {

using panda::home_joints;
using panda::PandaMotion;
using sim::PandaJoints;

// Metres from the fingertips up to the lowest point of the hand's own capsules, less a
// clearance: how deep into an object the fingers can go before the hand touches its top.
double finger_reach() {
  const sim::PandaKinematics kin;
  const sim::PandaFrames f = kin.forward(home_joints());
  const Eigen::Isometry3d& tcp = f[sim::PandaFrame::kTcp];
  const Eigen::Vector3d approach = tcp.linear().col(2);
  const sim::PandaGeometry g = sim::PandaBody::geometry(f, sim::kPandaMaxOpening);
  double reach = std::numeric_limits<double>::infinity();
  for (const sim::PandaCapsule& c : g.capsules)
    if (c.link == sim::kPandaHandLink)
      for (const Eigen::Vector3d& end : {c.a, c.b})
        reach = std::min(reach, (tcp.translation() - end).dot(approach) - c.radius);
  return std::max(0.0, reach - panda::kHandClearance);
}

FailureMode motion_mode(bool timeout) {
  return timeout ? FailureMode::kTimeout : FailureMode::kCollision;
}

ExecutionResult failed(FailureMode mode, const std::string& why) {
  ExecutionResult r;
  r.ok = false;
  r.mode = mode;
  r.failure = why;
  return r;
}

// Points per u_ξ input: the executor's setting, else the model's training value, else all.
int net_points(const PandaExecutorParams& p, const PairCollisionModel* model) {
  if (p.cloud_points > 0) return p.cloud_points;
  return model && model->input_points() > 0 ? model->input_points() : 0;
}

// The request's view as the executor reads it; throws nerp::Error naming what is missing.
const Perceived& checked_view(const sim::World& world, const ExecutionRequest& request) {
  NERP_CHECK(world.contains(request.world_id),
             "panda: no object with World id " + std::to_string(request.world_id));
  NERP_CHECK(request.perceived,
             "panda: the request has no perceived view (the grasp needs the observed cloud)");
  const Perceived& per = *request.perceived;
  NERP_CHECK(request.node >= 0 && request.node < static_cast<int>(per.clouds.size()),
             "panda: request.node " + std::to_string(request.node) + " is not a perceived node (" +
                 std::to_string(per.clouds.size()) + " nodes)");
  return per;
}

// Carrying out a planned grasp and placement of World object `id`: pick, carry, place. Each
// stage returns the failure, or nullopt when it went through.
class PickAndPlace {
 public:
  // before: the object's pose when the execute began (a bad placement is undone to it).
  PickAndPlace(PandaMotion& motion, sim::World& world, int id, const Eigen::Isometry3d& before,
               const PandaExecutorParams& p, const panda::GraspPlan& grasp,
               const panda::PlacePlan& place)
      : motion_(motion),
        world_(world),
        id_(id),
        p_(p),
        grasp_(grasp),
        place_(place),
        before_(before) {}

  // Approach, descend, close, lift.
  std::optional<ExecutionResult> pick() {
    motion_.opening = grasp_.grasp.opening;
    bool timeout = false;
    if (std::string why = motion_.mppi_to(grasp_.pre, nullptr, nullptr, timeout); !why.empty())
      return failed(motion_mode(timeout), "approaching: " + why);
    if (std::string why = motion_.follow(grasp_.down); !why.empty())
      return failed(FailureMode::kCollision, "descending to the grasp: " + why);
    motion_.opening = std::max(0.0, std::min(grasp_.grasp.object_width, sim::kPandaMaxOpening));
    motion_.held = id_;
    const Eigen::Isometry3d tcp = motion_.kinematics().tcp(motion_.q());
    if (p_.physical_grasp) {
      // The fingers close from the grasp's opening; the object settles between them.
      motion_.grip =
          world_.grip(id_, tcp, grasp_.grasp.opening, sim::kPandaFingerSize / 2, p_.grip);
      world_.set_pose(id_, motion_.grip->object_pose());
      motion_.opening = std::clamp(motion_.grip->gap(), 0.0, sim::kPandaMaxOpening);
    }
    motion_.held_in_tcp = tcp.inverse() * world_.pose(id_);
    motion_.last_free_held = world_.pose(id_);
    motion_.held_rest_low = world_.bounds(id_).first.z();
    motion_.record();
    if (std::string why = motion_.follow(grasp_.up); !why.empty())
      return drop(FailureMode::kCollision, "lifting: " + why);
    return std::nullopt;
  }

  // Carry to above the place (MPPI with u_ξ on the held cloud) and lower.
  std::optional<ExecutionResult> carry(const panda::HeldCloud& held,
                                       const std::vector<panda::OtherCloud>& others) {
    bool timeout = false;
    if (std::string why = motion_.mppi_to(place_.pre, &held, &others, timeout); !why.empty())
      return drop(motion_mode(timeout), "carrying: " + why);
    if (std::string why = motion_.follow(place_.down); !why.empty()) {
      if (!p_.guarded_place || !motion_.held_hit)
        return drop(FailureMode::kCollision, "lowering: " + why);
      // Guarded: the object stays where it last was free, to be released from there.
      world_.set_pose(id_, motion_.last_free_held);
      lowered_ = motion_.followed;
      return std::nullopt;
    }
    lowered_ = place_.down.size();
    return std::nullopt;
  }

  // Whether a contact ended the descent (guarded_place): it stopped short of its last waypoint.
  bool guarded() const { return lowered_ < place_.down.size(); }

  // Release (physics settles the object), open, retreat along the descent; then judge where
  // the object came to rest.
  ExecutionResult release() {
    motion_.held = 0;
    motion_.grip.reset();
    motion_.opening = grasp_.grasp.opening;
    world_.settle(id_,
                  sim::SettleParams{p_.settle_drop, panda::kSettleSeconds, panda::kSettleStep});
    motion_.record();
    // Back up the descent through the waypoints above the hand: a full descent stands at the
    // last one, a guarded one short of waypoint lowered_.
    const std::size_t above = guarded() ? lowered_ : std::max<std::size_t>(lowered_, 1) - 1;
    std::vector<PandaJoints> back(place_.down.begin(),
                                  place_.down.begin() + static_cast<std::ptrdiff_t>(above));
    std::reverse(back.begin(), back.end());
    back.push_back(place_.pre);
    const std::string retreat = motion_.follow(back);
    if (const std::string bad = judge(FailureMode::kPlacement); !bad.empty())
      return failed(FailureMode::kPlacement, bad);
    if (!retreat.empty()) return failed(FailureMode::kCollision, "retreating: " + retreat);
    ExecutionResult ok;
    ok.ok = true;
    return ok;
  }

 private:
  // Where the object came to rest (or was left), judged as the teleport executor does; a bad
  // placement is undone (the object back where it stood before the execute).
  std::string judge(FailureMode mode) {
    std::string bad =
        placement_fault(world_, id_, p_.max_rest_height, mode == FailureMode::kPlacement);
    if (!bad.empty()) world_.set_pose(id_, before_);
    return bad;
  }

  // A failure while holding: the object drops from its last contact-free pose.
  ExecutionResult drop(FailureMode mode, const std::string& why) {
    if (!motion_.held) return failed(mode, why);
    motion_.grip.reset();
    if (motion_.slipped) mode = FailureMode::kDrop;
    world_.set_pose(id_, motion_.last_free_held);
    motion_.held = 0;
    motion_.opening = grasp_.grasp.opening;
    world_.settle(id_, sim::SettleParams{0.0, panda::kSettleSeconds, panda::kSettleStep});
    motion_.record();
    if (const std::string bad = judge(mode); !bad.empty())
      return failed(mode, why + "; the dropped object " + bad + " (put back)");
    return failed(mode, why + "; the object dropped");
  }

  PandaMotion& motion_;
  sim::World& world_;
  int id_;
  const PandaExecutorParams& p_;
  const panda::GraspPlan& grasp_;
  const panda::PlacePlan& place_;
  Eigen::Isometry3d before_;
  std::size_t lowered_ = 0;  // descent waypoints reached (carry)
};

}  // namespace

struct PandaExecutor::Impl {
  PandaExecutorParams params;
  const PairCollisionModel* collision = nullptr;
  PandaJoints q = home_joints();
  sim::PandaConfig robot;
  std::vector<PandaFrame> frames;
  PandaStats stats;
  Rng own_rng{0x9a9da};
  double finger_reach = 0;  // finger_reach(): how deep the fingers may go into an object
  std::unique_ptr<PandaFeasibility> feasibility;
  // World id -> radians this executor has turned the object by its places (undo_turns).
  std::unordered_map<int, double> turned;
};

PandaExecutor::PandaExecutor(const PandaExecutorParams& params, const PairCollisionModel* collision)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->params = params;
  impl_->collision = collision;
  impl_->robot = params.robot;
  impl_->finger_reach = finger_reach();
  impl_->feasibility = std::make_unique<PandaFeasibility>(impl_->params, impl_->finger_reach);
}

PandaExecutor::~PandaExecutor() = default;

ExecutionResult PandaExecutor::execute(sim::World& world, const ExecutionRequest& request) {
  Impl& m = *impl_;
  const PandaExecutorParams& p = m.params;
  const int id = request.world_id;
  const Perceived& per = checked_view(world, request);
  Rng& rng = request.rng ? *request.rng : m.own_rng;
  Rng net_rng = rng.split("panda-net");
  m.frames.clear();
  m.robot = p.robot_for(world.table());
  PandaMotion motion(p, m.collision, world, m.robot, m.q, m.frames, m.stats, rng);
  motion.grasped = id;
  const Eigen::Isometry3d before = world.pose(id);
  // A new scene may have put an object where the last execute left the arm.
  if (motion.arm_distance(m.q, motion.opening, 0).distance < -panda::kContact) m.q = home_joints();
  motion.record();

  // The clouds: the object's, the others' (nodes and unmatched segments) for grasping, thinned
  // copies with bounding spheres for u_xi.
  const Mat& object_cloud = per.clouds[static_cast<std::size_t>(request.node)];
  NERP_CHECK(object_cloud.rows() > 0,
             "panda: node " + std::to_string(request.node) + " has no points");
  const std::vector<Mat> others = panda::obstacle_clouds(per, request.node);
  const int points = net_points(p, m.collision);
  const std::vector<panda::OtherCloud> other_clouds = panda::other_clouds(others, points, net_rng);

  // A grasp of the observed cloud; the fingers reach into the object only as far as the hand
  // body allows.
  GraspParams grasp_params = p.grasp;
  grasp_params.finger_length = std::min(grasp_params.finger_length, m.finger_reach);
  const GraspResult grasps = plan_grasps(object_cloud, others, world.table(), grasp_params);
  if (grasps.empty()) return failed(FailureMode::kNoGrasp, grasps.summary());

  // A grasp and a placement, both reachable without contact.
  const panda::Placements places =
      panda::placements(request, p.max_placements,
                        p.undo_turns ? panda::undo_first(p.place_yaws, m.turned[id]) : p.place_yaws,
                        grasps.footprint_centre);
  panda::PlacementScreen screen(object_cloud, other_clouds, places, m.collision, p, points, net_rng,
                                m.stats.net_pairs);
  const panda::MotionPlan plan = panda::plan_motion(motion, grasps, places, screen, p, id);
  if (!plan.grasp) return failed(FailureMode::kNoIk, plan.failure);

  PickAndPlace run(motion, world, id, before, p, *plan.grasp, plan.place);
  if (std::optional<ExecutionResult> bad = run.pick()) return *bad;
  const panda::HeldCloud held =
      panda::held_cloud(object_cloud, panda::thinned(object_cloud, points, net_rng),
                        motion.kinematics().tcp(plan.grasp->down.back()));
  if (std::optional<ExecutionResult> bad = run.carry(held, other_clouds)) return *bad;
  if (run.guarded()) ++m.stats.guarded_releases;
  ExecutionResult done = run.release();
  if (done.ok) m.turned[id] = sim::wrap_angle(m.turned[id] + plan.place.yaw);
  return done;
}

MoveFeasibility* PandaExecutor::feasibility() {
  return impl_->feasibility.get();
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
