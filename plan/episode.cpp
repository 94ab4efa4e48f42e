#include "plan/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace nerp::plan {
namespace {

using Clock = std::chrono::steady_clock;

// A reference point of each object in its own frame (the mean of its rendering mesh's
// vertices), so that position errors also see a tipped-over object.
std::vector<Eigen::Vector3d> local_centres(const sim::SceneSpec& scene) {
  std::vector<Eigen::Vector3d> out;
  for (const sim::Shape& s : scene.shapes)
    out.push_back(s.mesh.vertices.rows() > 0
                      ? Eigen::Vector3d(s.mesh.vertices.cast<double>().colwise().mean().transpose())
                      : Eigen::Vector3d(0, 0, s.height / 2));
  return out;
}

}  // namespace

EpisodeParams EpisodeParams::from_config(const Config& s) {
  EpisodeParams p;
  p.perception = PerceptionParams::from_config(s.section("perception"));
  const Config cam = s.section("camera");
  p.view.camera = sim::CameraIntrinsics::from_config(cam, p.view.camera);
  p.poses = sim::CameraPoseRanges::from_config(cam, p.poses);
  p.view.render.noise = sim::DepthNoise::from_config(cam.section("noise"));
  p.view.render_scale = s.get_double("render_scale", p.view.render_scale, 0.01, 1.0);
  p.new_pose_per_observation = s.get_bool("new_pose_per_observation", false);
  p.horizon = s.get_string("horizon", "2k", {"2k", "k+1"}) == "2k" ? HorizonMode::kTwiceObjects
                                                                   : HorizonMode::kObjectsPlusOne;
  p.max_failed_executions = s.get_int("max_failed_executions", p.max_failed_executions, 1, 1000);
  p.thresholds = s.get_double_list("thresholds", p.thresholds, 0.0, 10.0);
  NERP_CHECK(!p.thresholds.empty(),
             where(s.file(), s.path().empty() ? "thresholds" : s.path() + ".thresholds") +
                 ": expected at least one radius");
  return p;
}

EpisodeResult run_episode(const sim::SceneSpec& scene, const Eigen::Isometry3d& camera_pose,
                          Policy& policy, Executor& executor, const EpisodeParams& params, Rng& rng,
                          const StepObserver& observer) {
  const int K = scene.size();
  NERP_CHECK(K >= 1, "run_episode: the scene has no objects");
  NERP_CHECK(
      scene.initial.size() == scene.shapes.size() && scene.target.size() == scene.shapes.size(),
      "run_episode: the scene needs an initial and a target pose for every object");
  NERP_CHECK(!params.thresholds.empty(), "run_episode: no success thresholds");
  sim::World world = sim::build_world(scene, scene.initial);
  std::vector<int> world_ids(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) world_ids[static_cast<std::size_t>(k)] = k + 1;
  const std::vector<Eigen::Vector3d> centres = local_centres(scene);

  // Separate streams for the camera noise and new poses, so that the policy's numbers do not
  // depend on whether noise is on.
  Rng noise_rng(rng.next_u64()), pose_rng(rng.next_u64());
  Rng* noise = params.view.render.noise.enabled() ? &noise_rng : nullptr;
  auto next_pose = [&] {
    return params.new_pose_per_observation ? sim::RayCastCamera::sample_pose(params.poses, pose_rng)
                                           : camera_pose;
  };
  PerceivedTarget target;  // the target view, rendered and segmented once
  if (policy.uses_perception()) {
    const sim::World target_world = sim::build_world(scene, scene.target);
    const ViewGeometry view{params.view.camera.scaled(params.view.render_scale), next_pose()};
    target = perceive_target(render_view(target_world, view.pose, params.view, noise),
                             params.perception, &view);
  }
  auto errors = [&] {  // (K) ||true centre - target centre||
    std::vector<double> e(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      e[kk] = (world.pose(world_ids[kk]) * centres[kk] - scene.target[kk].isometry() * centres[kk])
                  .norm();
    }
    return e;
  };
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };

  EpisodeResult res;
  int h = -1, fails_in_row = 0;
  std::vector<FailedMove> failed_moves;  // since the last successful execution
  for (;;) {
    const Eigen::Isometry3d pose = next_pose();
    Perceived per;
    double perception_s = 0;
    if (policy.uses_perception()) {
      const auto t0 = Clock::now();
      const ViewGeometry view{params.view.camera.scaled(params.view.render_scale), pose};
      per = perceive(render_view(world, pose, params.view, noise), target, params.perception,
                     &view);
      perception_s = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (h < 0) {  // Algorithm 1 lines 2-3: the budget from the first segmentation
      const int k = policy.uses_perception() ? static_cast<int>(per.current_segments.size()) : K;
      h = params.horizon == HorizonMode::kTwiceObjects ? 2 * k : k + 1;
      res.horizon = h;
    }
    if (policy.uses_perception() && per.num_nodes() == 0) {
      res.end_reason = EndReason::kNoObjectPerceived;
      break;
    }
    if (h <= 0) {
      res.out_of_budget = true;
      res.end_reason = EndReason::kOutOfBudget;
      break;
    }
    DecisionContext ctx;
    ctx.perceived = policy.uses_perception() ? &per : nullptr;
    ctx.world = &world;
    ctx.scene = &scene;
    ctx.world_ids = &world_ids;
    ctx.table = &scene.table;
    ctx.horizon_left = h;
    ctx.step = res.actions;
    ctx.failed_moves = &failed_moves;
    EpisodeStep st;
    st.decision = policy.decide(ctx, rng);
    st.decision.timing.perception = perception_s;
    st.decision.timing.total += perception_s;
    st.horizon_left = h;
    st.camera_pose = pose;
    res.decision_seconds.push_back(st.decision.timing.total);
    if (st.decision.stop) {
      res.stopped_by_policy = true;
      res.end_reason = EndReason::kPolicyStop;
      break;
    }
    const Decision& d = st.decision;
    st.object = d.object >= 0 ? d.object
                : d.node >= 0 && d.node < static_cast<int>(per.node_object.size())
                    ? per.node_object[static_cast<std::size_t>(d.node)]
                    : -1;
    if (st.object < 0 || st.object >= K) {
      // No action to carry out (every proposal rejected, or no object under the segment): a
      // failed step that costs no budget.
      st.object = -1;
      st.execution.ok = false;
      // Counted by mode like an executor's failure, so the tables account for every one.
      st.execution.mode = d.node < 0 ? FailureMode::kNoAction : FailureMode::kNoObject;
      st.execution.failure = d.node < 0
                                 ? (d.reason.empty() ? to_string(st.execution.mode) : d.reason)
                                 : "no scene object under node " + std::to_string(d.node);
      res.failure_modes[st.execution.mode] += 1;
    } else {
      ExecutionRequest req;
      req.world_id = world_ids[static_cast<std::size_t>(st.object)];
      req.delta = d.delta;
      req.decision = &st.decision;
      req.perceived = policy.uses_perception() ? &per : nullptr;
      req.node = d.node;
      Rng exec_rng = rng.split("execute").split(static_cast<std::uint64_t>(res.actions));
      req.rng = &exec_rng;
      st.execution = executor.execute(world, req);
      if (!st.execution.ok)
        res.failure_modes[st.execution.mode == FailureMode::kNone ? FailureMode::kOther
                                                                  : st.execution.mode] += 1;
      res.actions += 1;
    }
    if (st.execution.ok) {
      h -= 1;
      fails_in_row = 0;
      failed_moves.clear();  // the scene changed: what failed may fit now
    } else {
      if (st.object >= 0 && d.node >= 0 && d.node < per.num_nodes()) {
        const Vec3 from = per.graph.nodes.block<1, 3>(d.node, 0).transpose();
        failed_moves.push_back({from, from + d.delta});
      }
      res.failed_executions += 1;
      fails_in_row += 1;  // the horizon is given back (paper IV-C)
    }
    st.true_error = mean(errors());
    res.steps.push_back(st);
    if (observer) observer(res.steps.back(), policy.uses_perception() ? &per : nullptr, world);
    if (fails_in_row >= params.max_failed_executions) {
      res.end_reason = EndReason::kFailedExecutions;
      break;
    }
  }
  const std::vector<double> e = errors();
  res.final_error = mean(e);
  res.max_error = *std::max_element(e.begin(), e.end());
  for (const double tau : params.thresholds) res.success.push_back(res.max_error <= tau ? 1 : 0);
  return res;
}

}  // namespace nerp::plan
