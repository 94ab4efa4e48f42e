#include "plan/baseline_expert.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/error.h"

namespace nerp::plan {

ExpertPolicyParams ExpertPolicyParams::from_config(const Config& c) {
  ExpertPolicyParams p;
  p.expert.storage_gap = c.get_double("storage_gap", p.expert.storage_gap, 0, 0.5);
  p.expert.edge_margin = c.get_double("edge_margin", p.expert.edge_margin, 0, 0.5);
  p.expert.storage_attempts = c.get_int("storage_attempts", p.expert.storage_attempts, 1, 1000000);
  p.expert.reselect_each_step = c.get_bool("reselect_each_step", p.expert.reselect_each_step);
  p.goal_tolerance = c.get_double("goal_tolerance", p.goal_tolerance, 1e-6, 0.1);
  return p;
}

// A copy of the true world the expert may move objects in while it looks for spots (the
// context's world is const), rebuilt at every episode start and re-synchronised each decision.
struct ExpertPolicy::State {
  std::optional<sim::World> world;  // scene object k has id k + 1
  const sim::SceneSpec* scene = nullptr;
  int picked = -1;  // scene object being brought to its goal, or -1
};

ExpertPolicy::ExpertPolicy(const ExpertPolicyParams& params)
    : params_(params), state_(std::make_unique<State>()) {}
ExpertPolicy::~ExpertPolicy() = default;

Decision ExpertPolicy::decide(const DecisionContext& ctx, Rng& rng) {
  const auto t0 = std::chrono::steady_clock::now();
  NERP_CHECK(ctx.world && ctx.scene && ctx.world_ids,
             "expert policy: the decision context needs the true world, scene and world ids");
  const sim::SceneSpec& scene = *ctx.scene;
  const int n = scene.size();
  NERP_CHECK(static_cast<int>(ctx.world_ids->size()) == n,
             "expert policy: world_ids has " + std::to_string(ctx.world_ids->size()) +
                 " entries for a scene of " + std::to_string(n) + " objects");
  State& s = *state_;
  if (ctx.step == 0 || !s.world || s.scene != &scene) {
    s.world.emplace(sim::build_world(scene, scene.initial));
    s.scene = &scene;
    s.picked = -1;
  }
  sim::World& w = *s.world;
  std::vector<sim::PlanarPose> now(n);
  for (int k = 0; k < n; ++k) {
    w.set_pose(k + 1, ctx.world->pose((*ctx.world_ids)[k]));
    now[k] = sim::PlanarPose::from_isometry(w.pose(k + 1));
  }
  auto at_goal = [&](int k) {
    return std::hypot(now[k].x - scene.target[k].x, now[k].y - scene.target[k].y) <=
           params_.goal_tolerance;
  };
  auto finish = [&](Decision d) {
    d.timing.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  };
  auto move = [&](int k, const sim::PlanarPose& to, bool to_goal) {
    Decision d;
    d.object = k;
    d.delta = Vec3(static_cast<float>(to.x - now[k].x), static_cast<float>(to.y - now[k].y), 0);
    d.to_goal = to_goal;
    return finish(d);
  };

  std::vector<int> pending;
  for (int k = 0; k < n; ++k)
    if (!at_goal(k)) pending.push_back(k);
  if (params_.expert.reselect_each_step || (s.picked >= 0 && at_goal(s.picked))) s.picked = -1;
  // An object whose goal cannot be freed (no storage spot for its occupant) is given up for
  // this decision and another is tried, as the datagen expert does.
  while (!pending.empty()) {
    if (s.picked < 0) s.picked = pending[rng.below(pending.size())];
    const int i = s.picked;
    const sim::PlanarPose& goal = scene.target[i];
    w.set_pose(i + 1, goal);
    const std::vector<int> occupants = w.colliding_with(i + 1);
    w.set_pose(i + 1, ctx.world->pose((*ctx.world_ids)[i]));
    if (occupants.empty()) return move(i, goal, true);
    const int j = occupants[rng.below(occupants.size())] - 1;
    if (sim::move_to_storage(w, j + 1, i + 1, goal, params_.expert, rng))
      return move(j, sim::PlanarPose::from_isometry(w.pose(j + 1)), false);
    pending.erase(std::find(pending.begin(), pending.end(), i));
    s.picked = -1;
  }
  Decision d;
  d.stop = true;
  return finish(d);
}

}  // namespace nerp::plan
