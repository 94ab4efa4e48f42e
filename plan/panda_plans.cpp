#include "plan/panda_plans.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "plan/panda_tuning.h"
#include "plan/perception.h"

namespace nerp::plan::panda {
namespace {

using sim::PandaJoints;

Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz) {
  Eigen::Isometry3d p = pose;
  p.translation().z() += dz;
  return p;
}

// The same gripper pose turned half a turn about its approach axis (the hand is symmetric).
Eigen::Isometry3d flipped(const Eigen::Isometry3d& pose) {
  return pose * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
}

// The grasp at TCP pose `tcp` when its pre-grasp is reachable and clear and its descent and
// lift are straight; the tally counts why not.
std::optional<GraspPlan> try_grasp(PandaMotion& motion, const GraspCandidate& g,
                                   const Eigen::Isometry3d& tcp, const PandaExecutorParams& p,
                                   const PandaJoints& q, int id, Tally& tally) {
  const Eigen::Isometry3d pre_pose = raised(tcp, p.approach_height);
  const std::optional<PandaJoints> pre = motion.solve(pre_pose, q);
  if (!tally.reachable(pre)) return std::nullopt;
  if (!tally.clear(motion.arm_distance(*pre, g.opening, 0).distance > p.arm_clearance))
    return std::nullopt;
  GraspPlan gp{g, tcp, *pre, motion.line(*pre, pre_pose, tcp, g.opening, 0), {}};
  if (!tally.straight(!gp.down.empty())) return std::nullopt;
  // Holding the object: its own contact with the fingers is no longer a collision.
  gp.up = motion.line(gp.down.back(), tcp, raised(tcp, p.lift_height), g.object_width, id);
  if (!tally.straight(!gp.up.empty())) return std::nullopt;
  return gp;
}

// The placement of grasp gp's object moved by places.motion(i, j): the hand keeps its grip, so
// the place pose is the grasp's pose moved with the object, or that pose turned by pi about the
// approach (the same fingers' footprint). Of the two, the one whose pre-place joints are nearer
// the lift's is tried first: a turned object can ask the wrist for most of a turn one way and
// little the other, and a long joint move sweeps the held object low across the table.
std::optional<PlacePlan> try_place(PandaMotion& motion, const GraspPlan& gp,
                                   const Placements& places, std::size_t i, std::size_t j,
                                   const PandaExecutorParams& p, int id, Tally& tally) {
  const double width = gp.grasp.object_width;
  const PandaJoints& lifted = gp.up.back();
  struct Option {
    Eigen::Isometry3d pose;
    std::optional<PandaJoints> pre;
    double distance = 0;
  };
  std::vector<Option> options;
  for (const Eigen::Isometry3d& pose :
       {places.motion(i, j) * gp.tcp, flipped(places.motion(i, j) * gp.tcp)}) {
    Option o{pose, motion.solve(raised(pose, p.approach_height), lifted), 0};
    if (!tally.reachable(o.pre)) continue;
    o.distance = (*o.pre - lifted).norm();
    options.push_back(std::move(o));
  }
  // A swap, not std::stable_sort: its scratch buffer ignores Eigen's over-alignment.
  if (options.size() == 2 && options[1].distance < options[0].distance)
    std::swap(options[0], options[1]);
  for (const Option& o : options) {
    if (!tally.clear(motion.arm_distance(*o.pre, width, id).distance > p.arm_clearance)) continue;
    std::vector<PandaJoints> down =
        motion.line(*o.pre, raised(o.pose, p.approach_height), o.pose, width, id);
    if (!tally.straight(!down.empty())) continue;
    return PlacePlan{places.shifts[i], places.yaws[j], *o.pre, std::move(down)};
  }
  return std::nullopt;
}

}  // namespace

std::string Tally::summary() const {
  return std::to_string(unreachable) + " without IK, " + std::to_string(crowded) +
         " within arm_clearance, " + std::to_string(bent) + " without a straight segment";
}

Eigen::Isometry3d Placements::motion(std::size_t i, std::size_t j) const {
  return Eigen::Translation3d(shifts[i] + pivot) *
         Eigen::AngleAxisd(yaws[j], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-pivot);
}

Placements placements(const ExecutionRequest& request, int max_placements,
                      const std::vector<double>& yaws, const Eigen::Vector3d& pivot) {
  NERP_CHECK(!yaws.empty(), "panda: no place yaw to try");
  Placements places;
  places.yaws = yaws;
  places.pivot = Eigen::Vector3d(pivot.x(), pivot.y(), 0);
  std::vector<Eigen::Vector3d>& shifts = places.shifts;
  if (!request.decision || request.decision->placement_points.rows() == 0) {
    shifts.push_back(Eigen::Vector3d(request.delta.x(), request.delta.y(), 0));
    return places;
  }
  const Mat& pts = request.decision->placement_points;    // (M, 3)
  const RowVec& cost = request.decision->placement_cost;  // (M)
  const Eigen::Vector3d position =
      request.perceived->graph.nodes.block<1, 3>(request.node, 0).transpose().cast<double>();
  std::vector<Index> order(static_cast<std::size_t>(pts.rows()));
  std::iota(order.begin(), order.end(), Index{0});
  if (cost.size() == pts.rows())
    std::stable_sort(order.begin(), order.end(),
                     [&](Index a, Index b) { return cost(a) < cost(b); });
  for (const Index i : order) {
    if (static_cast<int>(shifts.size()) >= max_placements) break;
    Eigen::Vector3d s = pts.row(i).transpose().cast<double>() - position;
    s.z() = 0;
    shifts.push_back(s);
  }
  return places;
}

std::vector<double> undo_first(const std::vector<double>& yaws, double turned) {
  std::vector<double> out = yaws;
  // Whole micro-radians, so that yaws the config lists symmetrically (+-20 deg) tie exactly.
  const auto left = [turned](double yaw) {
    return std::llround(std::abs(sim::wrap_angle(turned + yaw)) * 1e6);
  };
  std::stable_sort(out.begin(), out.end(), [&](double a, double b) { return left(a) < left(b); });
  return out;
}

PlacementScreen::PlacementScreen(const Mat& object_cloud, const std::vector<OtherCloud>& others,
                                 const Placements& placements, const PairCollisionModel* model,
                                 const PandaExecutorParams& params, int points, Rng& rng,
                                 std::int64_t& net_pairs)
    : object_cloud_(object_cloud),
      others_(others),
      placements_(placements),
      model_(model),
      p_(params),
      points_(points),
      rng_(rng),
      net_pairs_(net_pairs),
      sphere_(bounding_sphere(to_columns(object_cloud))),
      free_at_(placements.shifts.size() * placements.yaws.size(), -1) {}

bool PlacementScreen::free(std::size_t shift, std::size_t yaw) {
  int& at = free_at_[shift * placements_.yaws.size() + yaw];
  if (at >= 0) return at == 1;
  at = 1;
  if (!model_) return true;
  const Eigen::Isometry3d motion = placements_.motion(shift, yaw);
  const Eigen::Matrix3Xd moved = motion * to_columns(thinned(object_cloud_, points_, rng_));
  Sphere ms = sphere_;
  ms.centre = motion * ms.centre;
  std::vector<CloudPair> pairs;
  for (const OtherCloud& o : others_)
    if ((ms.centre - o.sphere.centre).norm() <= ms.radius + o.sphere.radius + p_.collision_margin)
      pairs.push_back({to_rows(moved), o.points});
  if (pairs.empty()) return true;
  const std::vector<float> prob = model_->probabilities(pairs, rng_);
  net_pairs_ += static_cast<std::int64_t>(pairs.size());
  if (std::any_of(prob.begin(), prob.end(), [&](float x) { return x > p_.collision_threshold; }))
    at = 0;
  return at == 1;
}

int PlacementScreen::blocked() const {
  return static_cast<int>(std::count(free_at_.begin(), free_at_.end(), 0));
}

MotionPlan plan_motion(PandaMotion& motion, const GraspResult& grasps, const Placements& places,
                       PlacementScreen& screen, const PandaExecutorParams& p, int id) {
  MotionPlan plan;
  int reachable_grasps = 0;
  Tally grasp_tally, place_tally;
  for (const GraspCandidate& g : grasps.candidates)
    for (const Eigen::Isometry3d& tcp : {g.tcp_pose(), flipped(g.tcp_pose())}) {
      if (reachable_grasps >= p.max_grasp_plans) break;
      std::optional<GraspPlan> gp = try_grasp(motion, g, tcp, p, motion.q(), id, grasp_tally);
      if (!gp) continue;
      ++reachable_grasps;
      for (std::size_t i = 0; i < places.shifts.size(); ++i)
        for (std::size_t j = 0; j < places.yaws.size(); ++j) {
          if (!screen.free(i, j)) continue;
          if (std::optional<PlacePlan> place =
                  try_place(motion, *gp, places, i, j, p, id, place_tally)) {
            plan.grasp = std::move(gp);
            plan.place = std::move(*place);
            return plan;
          }
        }
    }
  if (reachable_grasps == 0)
    plan.failure = "none of " + std::to_string(grasps.candidates.size()) +
                   " grasp(s) has a reachable, collision-free approach (" + grasp_tally.summary() +
                   ")";
  else
    plan.failure = "none of " + std::to_string(places.shifts.size()) + " placement(s) x " +
                   std::to_string(places.yaws.size()) + " yaw(s) is free and reachable for " +
                   std::to_string(reachable_grasps) + " reachable grasp(s) (" +
                   std::to_string(screen.blocked()) + " blocked by u_xi; " + place_tally.summary() +
                   ")";
  return plan;
}

}  // namespace nerp::plan::panda
