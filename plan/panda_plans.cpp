#include "plan/panda_plans.h"

#include <algorithm>
#include <numbers>
#include <numeric>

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

// The placement of grasp gp's object shifted by `shift`: the hand keeps its grip, so the place
// pose is the grasp's pose moved with the object.
std::optional<PlacePlan> try_place(PandaMotion& motion, const GraspPlan& gp,
                                   const Eigen::Vector3d& shift, const PandaExecutorParams& p,
                                   int id, Tally& tally) {
  const double width = gp.grasp.object_width;
  const Eigen::Isometry3d place_pose = Eigen::Translation3d(shift) * gp.tcp;
  const Eigen::Isometry3d place_pre = raised(place_pose, p.approach_height);
  const std::optional<PandaJoints> q_pre = motion.solve(place_pre, gp.up.back());
  if (!tally.reachable(q_pre)) return std::nullopt;
  if (!tally.clear(motion.arm_distance(*q_pre, width, id).distance > p.arm_clearance))
    return std::nullopt;
  std::vector<PandaJoints> down = motion.line(*q_pre, place_pre, place_pose, width, id);
  if (!tally.straight(!down.empty())) return std::nullopt;
  return PlacePlan{shift, *q_pre, std::move(down)};
}

}  // namespace

std::string Tally::summary() const {
  return std::to_string(unreachable) + " without IK, " + std::to_string(crowded) +
         " within arm_clearance, " + std::to_string(bent) + " without a straight segment";
}

std::vector<Eigen::Vector3d> placement_shifts(const ExecutionRequest& request, int max_placements) {
  std::vector<Eigen::Vector3d> shifts;
  if (!request.decision || request.decision->placement_points.rows() == 0) {
    shifts.push_back(Eigen::Vector3d(request.delta.x(), request.delta.y(), 0));
    return shifts;
  }
  const Mat& pts = request.decision->placement_points;    // (M, 3)
  const RowVec& cost = request.decision->placement_cost;  // (M)
  std::vector<Index> order(static_cast<std::size_t>(pts.rows()));
  std::iota(order.begin(), order.end(), Index{0});
  if (cost.size() == pts.rows())
    std::stable_sort(order.begin(), order.end(),
                     [&](Index a, Index b) { return cost(a) < cost(b); });
  const Eigen::Vector3d centroid =
      request.perceived->graph.nodes.block<1, 3>(request.node, 0).transpose().cast<double>();
  for (const Index i : order) {
    if (static_cast<int>(shifts.size()) >= max_placements) break;
    Eigen::Vector3d s = pts.row(i).transpose().cast<double>() - centroid;
    s.z() = 0;
    shifts.push_back(s);
  }
  return shifts;
}

PlacementScreen::PlacementScreen(const Mat& object_cloud, const std::vector<OtherCloud>& others,
                                 const std::vector<Eigen::Vector3d>& shifts,
                                 const PairCollisionModel* model, const PandaExecutorParams& params,
                                 int points, Rng& rng, std::int64_t& net_pairs)
    : object_cloud_(object_cloud),
      others_(others),
      shifts_(shifts),
      model_(model),
      p_(params),
      points_(points),
      rng_(rng),
      net_pairs_(net_pairs),
      free_at_(shifts.size(), -1) {}

bool PlacementScreen::free(std::size_t i) {
  if (free_at_[i] >= 0) return free_at_[i] == 1;
  free_at_[i] = 1;
  if (!model_) return true;
  Eigen::Matrix3Xd moved = to_columns(thinned(object_cloud_, points_, rng_));
  moved.colwise() += shifts_[i];
  Sphere ms = bounding_sphere(to_columns(object_cloud_));
  ms.centre += shifts_[i];
  std::vector<CloudPair> pairs;
  for (const OtherCloud& o : others_)
    if ((ms.centre - o.sphere.centre).norm() <= ms.radius + o.sphere.radius + p_.collision_margin)
      pairs.push_back({to_rows(moved), o.points});
  if (pairs.empty()) return true;
  const std::vector<float> prob = model_->probabilities(pairs, rng_);
  net_pairs_ += static_cast<std::int64_t>(pairs.size());
  if (std::any_of(prob.begin(), prob.end(), [&](float x) { return x > p_.collision_threshold; }))
    free_at_[i] = 0;
  return free_at_[i] == 1;
}

int PlacementScreen::blocked() const {
  return static_cast<int>(std::count(free_at_.begin(), free_at_.end(), 0));
}

MotionPlan plan_motion(PandaMotion& motion, const GraspResult& grasps,
                       const std::vector<Eigen::Vector3d>& shifts, PlacementScreen& screen,
                       const PandaExecutorParams& p, int id) {
  MotionPlan plan;
  int reachable_grasps = 0;
  Tally grasp_tally, place_tally;
  for (const GraspCandidate& g : grasps.candidates)
    for (const Eigen::Isometry3d& tcp : {g.tcp_pose(), flipped(g.tcp_pose())}) {
      if (reachable_grasps >= kMaxGraspPlans) break;
      std::optional<GraspPlan> gp = try_grasp(motion, g, tcp, p, motion.q(), id, grasp_tally);
      if (!gp) continue;
      ++reachable_grasps;
      for (std::size_t i = 0; i < shifts.size(); ++i) {
        if (!screen.free(i)) continue;
        if (std::optional<PlacePlan> place =
                try_place(motion, *gp, shifts[i], p, id, place_tally)) {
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
    plan.failure = "none of " + std::to_string(shifts.size()) + " placement(s) is free " +
                   "and reachable for " + std::to_string(reachable_grasps) +
                   " reachable grasp(s) (" + std::to_string(screen.blocked()) +
                   " blocked by u_xi; " + place_tally.summary() + ")";
  return plan;
}

}  // namespace nerp::plan::panda
