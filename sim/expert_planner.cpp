#include "sim/expert_planner.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace nerp::sim {
namespace {

bool same_pose(const PlanarPose& a, const PlanarPose& b) {
  return std::hypot(a.x - b.x, a.y - b.y) < 1e-9 && std::abs(wrap_angle(a.yaw - b.yaw)) < 1e-9;
}

}  // namespace

// Declared in the header: plan/'s expert policy takes the same storage moves.
bool move_to_storage(World& w, int j, int i, const PlanarPose& goal_i, const ExpertParams& p,
                     Rng& rng) {
  const TableSpec& t = w.table();
  const PlanarPose start = PlanarPose::from_isometry(w.pose(j));
  const PlanarPose i_now = PlanarPose::from_isometry(w.pose(i));
  const double r = w.shape(j).radius;
  const double rx = std::max(0.0, t.half_x() - p.edge_margin - r),
               ry = std::max(0.0, t.half_y() - p.edge_margin - r);
  for (int a = 0; a < p.storage_attempts; ++a) {
    const PlanarPose s{rng.uniform(-rx, rx), rng.uniform(-ry, ry), start.yaw};
    w.set_pose(j, s);
    if (!w.on_table(j, p.edge_margin) || !w.colliding_with(j, p.storage_gap).empty()) continue;
    w.set_pose(i, goal_i);
    const bool blocks_goal = w.collides(j, i, p.storage_gap);
    w.set_pose(i, i_now);
    if (!blocks_goal) return true;
  }
  w.set_pose(j, start);
  return false;
}

namespace {

ExpertStep record(int object, const PlanarPose& from, const PlanarPose& to, bool to_goal) {
  ExpertStep s;
  s.object = object;
  s.translation = Eigen::Vector3d(to.x - from.x, to.y - from.y, 0);
  s.yaw_change = wrap_angle(to.yaw - from.yaw);
  s.to_goal = to_goal;
  s.from = from;
  s.to = to;
  return s;
}

}  // namespace

ExpertResult solve_with_expert(const SceneSpec& scene, Rng& rng, const ExpertParams& p) {
  const int n = scene.size();
  NERP_CHECK(n >= 1 && scene.initial.size() == scene.shapes.size() &&
                 scene.target.size() == scene.shapes.size(),
             "solve_with_expert: scene needs one initial and one target pose per object");
  NERP_CHECK(p.max_steps >= 0,
             "expert.max_steps: expected >= 0 (0 = 2N), got " + std::to_string(p.max_steps));
  NERP_CHECK(p.storage_attempts > 0,
             "expert.storage_attempts: expected > 0, got " + std::to_string(p.storage_attempts));
  const int max_steps = p.max_steps > 0 ? p.max_steps : 2 * n;
  World w = build_world(scene, scene.initial);  // object k has id k + 1
  std::vector<PlanarPose> now = scene.initial;
  ExpertResult result;
  auto at_goal = [&](int k) { return same_pose(now[k], scene.target[k]); };
  auto move = [&](int k, const PlanarPose& to, bool to_goal) {
    result.steps.push_back(record(k, now[k], to, to_goal));
    now[k] = to;
    w.set_pose(k + 1, to);
  };

  // A failed storage search costs no step, so bound them too: after n failed searches (each
  // storage_attempts random spots) the problem counts as unsolved. Never a hang.
  int failed_searches = 0;
  while (failed_searches < n && static_cast<int>(result.steps.size()) < max_steps) {
    std::vector<int> pending;
    for (int k = 0; k < n; ++k)
      if (!at_goal(k)) pending.push_back(k);
    if (pending.empty()) break;
    const int i = pending[rng.below(pending.size())];
    const PlanarPose& goal = scene.target[i];
    // Occupants: objects that i would collide with at its goal.
    const PlanarPose i_now = now[i];
    w.set_pose(i + 1, goal);
    std::vector<int> occupants = w.colliding_with(i + 1);
    w.set_pose(i + 1, i_now);
    bool stuck = false, moved_occupant = false;
    while (!occupants.empty() && static_cast<int>(result.steps.size()) < max_steps) {
      const int j = occupants[rng.below(occupants.size())] - 1;
      if (!move_to_storage(w, j + 1, i + 1, goal, p, rng)) {
        stuck = true;
        ++failed_searches;
        break;
      }
      const PlanarPose stored = PlanarPose::from_isometry(w.pose(j + 1));
      w.set_pose(j + 1, now[j]);
      move(j, stored, false);
      moved_occupant = true;
      if (p.reselect_each_step) break;
      w.set_pose(i + 1, goal);
      occupants = w.colliding_with(i + 1);
      w.set_pose(i + 1, i_now);
    }
    if (stuck || !occupants.empty() || (p.reselect_each_step && moved_occupant)) continue;
    if (static_cast<int>(result.steps.size()) < max_steps) move(i, goal, true);
  }
  result.success = true;
  for (int k = 0; k < n; ++k) result.success = result.success && at_goal(k);
  result.final_poses = now;
  return result;
}

ExpertEvaluation evaluate_expert(const SceneSamplerParams& scenes, int count, const Rng& rng,
                                 const ExpertParams& params) {
  NERP_CHECK(count > 0, "evaluate_expert: count: expected > 0, got " + std::to_string(count));
  SceneSampler sampler(scenes);
  ExpertEvaluation ev;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < count; ++k) {
    Rng scene_rng = rng.split("scene").split(static_cast<std::uint64_t>(k));
    const std::optional<SceneSpec> scene = sampler.sample(scene_rng);
    if (!scene) {
      ++ev.skipped;
      continue;
    }
    Rng expert_rng = rng.split("expert").split(static_cast<std::uint64_t>(k));
    const ExpertResult r = solve_with_expert(*scene, expert_rng, params);
    ++ev.problems;
    if (!r.success) continue;
    ++ev.successes;
    const double s = static_cast<double>(r.steps.size());
    sum += s;
    sum2 += s * s;
  }
  if (ev.problems > 0) ev.success_rate = static_cast<double>(ev.successes) / ev.problems;
  if (ev.successes > 0) {
    ev.mean_steps = sum / ev.successes;
    ev.std_steps = std::sqrt(std::max(0.0, sum2 / ev.successes - ev.mean_steps * ev.mean_steps));
  }
  return ev;
}

}  // namespace nerp::sim
