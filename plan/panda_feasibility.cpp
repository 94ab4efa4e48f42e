#include "plan/panda_feasibility.h"

#include <array>
#include <cmath>
#include <numbers>

#include "plan/grasp.h"
#include "plan/panda_clouds.h"
#include "plan/panda_motion.h"

namespace nerp::plan {
namespace {

constexpr double kCell = 0.005;                            // metres
constexpr double kYawCell = 2.5 * std::numbers::pi / 180;  // radians
// The grasps of a node that are tried: the best candidates, each also turned by pi (the
// executor tries up to panda.max_grasp_plans reachable ones).
constexpr std::size_t kGraspsTried = 3;

Eigen::Isometry3d shifted(const Eigen::Isometry3d& pose, const Vec3& shift, double dz = 0) {
  Eigen::Isometry3d p = pose;
  p.translation() += Eigen::Vector3d(shift.x(), shift.y(), dz);
  return p;
}

// The top-down TCP pose with its finger axis at `yaw` (GraspCandidate::tcp_pose's frame).
Eigen::Isometry3d top_down(const Eigen::Vector3d& at, double yaw) {
  GraspCandidate g;
  g.tcp = at;
  g.yaw = yaw;
  return g.tcp_pose();
}

}  // namespace

PandaFeasibility::PandaFeasibility(const PandaExecutorParams& params, double finger_reach)
    : p_(params), finger_reach_(finger_reach) {}

void PandaFeasibility::locate_robot(const sim::TableSpec& world_table,
                                    const Eigen::Isometry3d& planner_from_world) {
  sim::PandaConfig robot = p_.robot_for(world_table);  // as the executor places it (world)
  robot.base = planner_from_world * robot.base;
  located_ = robot;
}

void PandaFeasibility::prepare(const Perceived& per, const sim::TableSpec& table) {
  // The estimated table's sides differ from the true ones (and robot_for puts the base beside
  // the longer side), so the robot comes from locate_robot when the episode gave it.
  const sim::PandaConfig robot = located_ ? *located_ : p_.robot_for(table);
  if (!kin_ || !robot.base.isApprox(base_)) {
    base_ = robot.base;
    kin_ = std::make_unique<sim::PandaKinematics>(robot);
    ik_ = std::make_unique<sim::PandaIk>(*kin_, p_.ik);
    seed_only_ = std::make_unique<sim::PandaIk>(*kin_, panda::without_restarts(p_.ik));
    reach_.clear();
  }
  grasp_params_ = p_.grasp;
  grasp_params_.finger_length = std::min(grasp_params_.finger_length, finger_reach_);
  per_ = &per;
  unmatched_ = panda::unmatched_clouds(per);
  candidates_.assign(per.clouds.size(), {});
  grasps_.assign(per.clouds.size(), {});
  for (std::size_t i = 0; i < per.clouds.size(); ++i) {
    if (per.clouds[i].rows() == 0) continue;
    const GraspResult g = plan_grasps(
        per.clouds[i], panda::obstacle_clouds(per, static_cast<int>(i)), table, grasp_params_);
    for (std::size_t k = 0; k < std::min(kGraspsTried, g.candidates.size()); ++k) {
      candidates_[i].push_back(g.candidates[k]);
      const Eigen::Isometry3d pose = g.candidates[k].tcp_pose();
      grasps_[i].push_back(pose);
      grasps_[i].push_back(pose * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()));
    }
  }
}

bool PandaFeasibility::graspable(int node) const {
  return node >= 0 && node < static_cast<int>(grasps_.size()) &&
         !grasps_[static_cast<std::size_t>(node)].empty();
}

bool PandaFeasibility::feasible(int node, const Vec3& to, const Mat& offsets) {
  if (!graspable(node)) return false;
  const auto i = static_cast<std::size_t>(node);
  const Vec3 from = offsets.row(node).transpose();
  for (std::size_t k = 0; k < grasps_[i].size(); ++k)
    if (can_hold(grasps_[i][k], from) && can_hold(grasps_[i][k], to) &&
        hand_clear(node, candidates_[i][k / 2], to, offsets))
      return true;
  return false;
}

bool PandaFeasibility::hand_clear(int node, const GraspCandidate& g, const Vec3& to,
                                  const Mat& offsets) const {
  GraspCandidate at = g;
  at.tcp += Vec3d(to.x(), to.y(), 0);
  at.opening = at.object_width;  // closed on the object
  const std::array<GripperBox, 2> fingers = finger_boxes(at, grasp_params_);
  std::array<GripperBox, 3> boxes{fingers[0], fingers[1], palm_box(at, grasp_params_)};
  for (GripperBox& b : boxes) {  // swept from the pre-place pose down
    b.centre.z() += p_.approach_height / 2;
    b.half_extents.z() += p_.approach_height / 2;
  }
  // A neighbour farther than this from the TCP (x, y) cannot touch the hand.
  const double reach = at.object_width / 2 + grasp_params_.finger_width + 0.1;
  // No margin: the executor's own test is the arm's capsules against the scene, which a box
  // around each finger already over-approximates.
  const double margin = 0;
  const auto blocks = [&](const Mat& cloud, const Vec3& shift) {
    if (cloud.rows() == 0) return false;
    const Eigen::Vector2f lo =
        cloud.leftCols<2>().colwise().minCoeff().transpose() + shift.head<2>();
    const Eigen::Vector2f hi =
        cloud.leftCols<2>().colwise().maxCoeff().transpose() + shift.head<2>();
    const Eigen::Vector2f c = at.tcp.head<2>().cast<float>();
    if ((c.array() < lo.array() - static_cast<float>(reach)).any() ||
        (c.array() > hi.array() + static_cast<float>(reach)).any())
      return false;
    for (Index k = 0; k < cloud.rows(); ++k) {
      const Vec3d p = (cloud.row(k).transpose() + shift).cast<double>();
      for (const GripperBox& b : boxes)
        if (b.contains(p, margin)) return true;
    }
    return false;
  };
  for (int j = 0; j < static_cast<int>(per_->clouds.size()); ++j)
    if (j != node && blocks(per_->clouds[static_cast<std::size_t>(j)], offsets.row(j).transpose()))
      return false;
  for (const Mat& cloud : unmatched_)
    if (blocks(cloud, Vec3::Zero())) return false;
  return true;
}

bool PandaFeasibility::can_hold(const Eigen::Isometry3d& grasp, const Vec3& shift) {
  return reachable(shifted(grasp, shift)) && reachable(shifted(grasp, shift, p_.approach_height));
}

bool PandaFeasibility::reachable(const Eigen::Isometry3d& tcp) {
  const Eigen::Vector3d& t = tcp.translation();
  const double yaw = std::atan2(tcp.linear()(1, 1), tcp.linear()(0, 1));  // the finger axis
  const auto cell = [](double v, double size) { return std::lround(v / size); };
  const long cx = cell(t.x(), kCell), cy = cell(t.y(), kCell), cz = cell(t.z(), kCell);
  const long cyaw = cell(yaw < 0 ? yaw + 2 * std::numbers::pi : yaw, kYawCell);
  // 16 bits per coordinate (cells of +-327 m) and the yaw bin.
  const std::uint64_t key = (static_cast<std::uint64_t>(cx & 0xffff) << 48) |
                            (static_cast<std::uint64_t>(cy & 0xffff) << 32) |
                            (static_cast<std::uint64_t>(cz & 0xffff) << 16) |
                            static_cast<std::uint64_t>(cyaw & 0xffff);
  if (const auto it = reach_.find(key); it != reach_.end()) return it->second;
  ++ik_solves_;
  Rng rng(key);
  const Eigen::Isometry3d centre = top_down(Eigen::Vector3d(cx * kCell, cy * kCell, cz * kCell),
                                            static_cast<double>(cyaw) * kYawCell);
  const bool ok = panda::solve_waypoint(*kin_, *ik_, *seed_only_, centre, panda::home_joints(), rng)
                      .has_value();
  reach_.emplace(key, ok);
  return ok;
}

}  // namespace nerp::plan
