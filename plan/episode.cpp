#include "plan/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "plan/frames.h"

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

std::vector<double> object_errors(const sim::SceneSpec& scene, const sim::World& world) {
  const std::vector<Eigen::Vector3d> centres = local_centres(scene);
  std::vector<double> e(centres.size());
  for (std::size_t k = 0; k < centres.size(); ++k)
    e[k] =
        (world.pose(static_cast<int>(k) + 1) * centres[k] - scene.target[k].isometry() * centres[k])
            .norm();
  return e;
}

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
  p.failed_moves =
      s.get_string("failed_moves", "forget_on_success",
                   {"forget_on_success", "keep_until_unblocked"}) == "forget_on_success"
          ? FailedMoveForget::kOnSuccess
          : FailedMoveForget::kWhenUnblocked;
  p.thresholds = s.get_double_list("thresholds", p.thresholds, 0.0, 10.0);
  NERP_CHECK(!p.thresholds.empty(),
             where(s.file(), s.path().empty() ? "thresholds" : s.path() + ".thresholds") +
                 ": expected at least one radius");
  return p;
}

namespace {

// One episode of run_episode, step by step (docs/design.md §8.1). Random streams, in the order
// drawn: the camera noise's and the new poses' seeds from `rng` at construction, then per step
// the policy's draws from `rng` and the executor's stream rng.split("execute").split(action).
class EpisodeRun {
 public:
  EpisodeRun(const sim::SceneSpec& scene, const Eigen::Isometry3d& camera_pose, Policy& policy,
             Executor& executor, const EpisodeParams& params, Rng& rng)
      : scene_(scene),
        camera_pose_(camera_pose),
        policy_(policy),
        executor_(executor),
        p_(params),
        rng_(rng),
        K_(scene.size()),
        world_(sim::build_world(scene, scene.initial)),
        // Separate streams for the camera noise and new poses, so that the policy's numbers do
        // not depend on whether noise is on.
        noise_rng_(rng.next_u64()),
        pose_rng_(rng.next_u64()) {
    for (int k = 0; k < K_; ++k) world_ids_.push_back(k + 1);
    table_.spec = scene.table;
    if (policy_.uses_perception()) perceive_target_view();
    // The robot stands at the simulator's table; the planner judges its moves in its own frame.
    if (MoveFeasibility* f = executor_.feasibility())
      f->locate_robot(scene.table, table_from_world_);
  }

  EpisodeResult run(const StepObserver& observer) {
    for (;;) {
      EpisodeStep st;
      Perceived per;
      st.camera_pose = next_pose();
      const double perception_s = observe(st.camera_pose, per);
      if (ended(per)) break;
      st.decision = decide(per, perception_s);
      st.horizon_left = h_;
      res_.decision_seconds.push_back(st.decision.timing.total);
      if (st.decision.stop) {
        res_.stopped_by_policy = true;
        res_.end_reason = EndReason::kPolicyStop;
        break;
      }
      // The executor and the observer work in the world frame; the failed-move memory stays in
      // the planner's (perceived table) frame.
      const Vec3 planned_delta = st.decision.delta;
      Perceived per_in_world;
      const Perceived* seen = &per;
      if (estimated_) {
        st.decision = transformed(st.decision, table_.frame_from_table);
        per_in_world = transformed(per, table_.frame_from_table);
        seen = &per_in_world;
      }
      carry_out(st, *seen);
      account(st, per, planned_delta);
      st.true_error = mean_of(errors());
      res_.steps.push_back(st);
      if (observer) observer(res_.steps.back(), policy_.uses_perception() ? seen : nullptr, world_);
      if (fails_in_row_ >= p_.max_failed_executions) {
        res_.end_reason = EndReason::kFailedExecutions;
        break;
      }
    }
    judge_success();
    res_.table = table_;
    if (estimated_) {
      const auto [t_lo, t_hi] = std::minmax(scene_.table.size_x, scene_.table.size_y);
      const auto [e_lo, e_hi] = std::minmax(table_.spec.size_x, table_.spec.size_y);
      res_.table_extent_error = std::max(std::abs(t_lo - e_lo), std::abs(t_hi - e_hi));
    }
    return std::move(res_);
  }

 private:
  Rng* noise() { return p_.view.render.noise.enabled() ? &noise_rng_ : nullptr; }
  Eigen::Isometry3d next_pose() {
    return p_.new_pose_per_observation ? sim::RayCastCamera::sample_pose(p_.poses, pose_rng_)
                                       : camera_pose_;
  }

  // The target view, rendered and segmented once (Algorithm 1 line 1, target side); with
  // perception.table estimated, the table perceived in it first (and grown under the objects
  // segmented in it, with table_estimate.cover_objects). The world's axes are what a robot knows
  // from its base (frames from `nerp render --frames` carry them as T_base_camera).
  void perceive_target_view() {
    const sim::World target_world = sim::build_world(scene_, scene_.target);
    const Eigen::Isometry3d pose = next_pose();
    graph::ObservedCloud cloud = render_view(target_world, pose, p_.view, noise());
    if (p_.perception.table == TableSource::kEstimated) {
      table_ = perceive_table(cloud, Eigen::Matrix3d::Identity(), p_.perception, "target view");
      table_from_world_ = table_.frame_from_table.inverse();
      estimated_ = true;
    }
    const auto segment_target = [&] {
      const ViewGeometry view = view_of(pose);
      target_ = perceive_target(in_table(cloud), p_.perception, &view);
    };
    segment_target();
    if (estimated_ && cover_resting_objects(table_, target_.segments, p_.perception)) {
      table_from_world_ = table_.frame_from_table.inverse();
      segment_target();
    }
  }
  // An observation and its camera in the frame the planner works in.
  graph::ObservedCloud in_table(graph::ObservedCloud cloud) const {
    if (estimated_) return graph::transformed(cloud, table_from_world_);
    return cloud;
  }
  ViewGeometry view_of(const Eigen::Isometry3d& pose) const {
    return {p_.view.camera.scaled(p_.view.render_scale), table_from_world_ * pose};
  }

  // Perceives the world from `pose` into per (policies without perception: nothing); the
  // seconds it took. The first time, sets the budget (Algorithm 1 lines 2-3).
  double observe(const Eigen::Isometry3d& pose, Perceived& per) {
    double seconds = 0;
    if (policy_.uses_perception()) {
      const auto t0 = Clock::now();
      const ViewGeometry view = view_of(pose);
      per = perceive(in_table(render_view(world_, pose, p_.view, noise())), target_, p_.perception,
                     &view);
      seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (h_ < 0) {
      const int k = policy_.uses_perception() ? static_cast<int>(per.current_segments.size()) : K_;
      h_ = p_.horizon == HorizonMode::kTwiceObjects ? 2 * k : k + 1;
      res_.horizon = h_;
    }
    return seconds;
  }

  // Whether the episode ends before a decision: nothing perceived, or the budget spent
  // (Algorithm 1 lines 4-5).
  bool ended(const Perceived& per) {
    if (policy_.uses_perception() && per.num_nodes() == 0) {
      res_.end_reason = EndReason::kNoObjectPerceived;
      return true;
    }
    if (h_ <= 0) {
      res_.out_of_budget = true;
      res_.end_reason = EndReason::kOutOfBudget;
      return true;
    }
    return false;
  }

  Decision decide(const Perceived& per, double perception_s) {
    DecisionContext ctx;
    ctx.perceived = policy_.uses_perception() ? &per : nullptr;
    ctx.world = &world_;
    ctx.scene = &scene_;
    ctx.world_ids = &world_ids_;
    ctx.table = policy_.uses_perception() ? &table_.spec : &scene_.table;
    ctx.horizon_left = h_;
    ctx.step = res_.actions;
    ctx.failed_moves = &failed_moves_;
    // What the executor's robot can do (null for teleport), judged in the planner's frame.
    ctx.feasibility = executor_.feasibility();
    Decision d = policy_.decide(ctx, rng_);
    d.timing.perception = perception_s;
    d.timing.total += perception_s;
    return d;
  }

  // The decision's scene object, or -1 (the decision names none, or its node has none).
  int object_of(const Decision& d, const Perceived& per) const {
    return d.object >= 0 ? d.object
           : d.node >= 0 && d.node < static_cast<int>(per.node_object.size())
               ? per.node_object[static_cast<std::size_t>(d.node)]
               : -1;
  }

  // Hands the decision to the executor, or records a failed step without an action.
  void carry_out(EpisodeStep& st, const Perceived& per) {
    const Decision& d = st.decision;
    st.object = object_of(d, per);
    if (st.object < 0 || st.object >= K_) {
      // No action to carry out (every proposal rejected, or no object under the segment): a
      // failed step that costs no budget.
      st.object = -1;
      st.execution.ok = false;
      // Counted by mode like an executor's failure, so the tables account for every one.
      st.execution.mode = d.node < 0 ? FailureMode::kNoAction : FailureMode::kNoObject;
      st.execution.failure = d.node < 0
                                 ? (d.reason.empty() ? to_string(st.execution.mode) : d.reason)
                                 : "no scene object under node " + std::to_string(d.node);
      res_.failure_modes[st.execution.mode] += 1;
      return;
    }
    ExecutionRequest req;
    req.world_id = world_ids_[static_cast<std::size_t>(st.object)];
    req.delta = d.delta;
    req.decision = &st.decision;
    req.perceived = policy_.uses_perception() ? &per : nullptr;
    req.node = d.node;
    Rng exec_rng = rng_.split("execute").split(static_cast<std::uint64_t>(res_.actions));
    req.rng = &exec_rng;
    st.execution = executor_.execute(world_, req);
    if (!st.execution.ok)
      res_.failure_modes[st.execution.mode == FailureMode::kNone ? FailureMode::kOther
                                                                 : st.execution.mode] += 1;
    res_.actions += 1;
  }

  // Success spends one of the budget (line 33) and forgets the failed moves it may have
  // unblocked (episode.failed_moves); a failure gives the horizon back (paper IV-C) and is
  // remembered for failed_move_radius.
  void account(const EpisodeStep& st, const Perceived& per, const Vec3& planned_delta) {
    const Decision& d = st.decision;
    if (st.execution.ok) {
      h_ -= 1;
      fails_in_row_ = 0;
      const bool seen = d.node >= 0 && d.node < per.num_nodes();
      if (seen)
        forget_failed_moves(failed_moves_, per.graph.nodes.block<1, 3>(d.node, 0).transpose(),
                            p_.failed_moves);
      else
        failed_moves_.clear();  // nothing says where the scene changed
      return;
    }
    if (st.object >= 0 && d.node >= 0 && d.node < per.num_nodes()) {
      const Vec3 from = per.graph.nodes.block<1, 3>(d.node, 0).transpose();
      failed_moves_.push_back({from, from + planned_delta});
    }
    res_.failed_executions += 1;
    fails_in_row_ += 1;
  }

  std::vector<double> errors() const { return object_errors(scene_, world_); }
  static double mean_of(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }

  // Success on the true poses: every object's reference point within each threshold.
  void judge_success() {
    const std::vector<double> e = errors();
    res_.final_error = mean_of(e);
    res_.max_error = *std::max_element(e.begin(), e.end());
    for (const double tau : p_.thresholds) res_.success.push_back(res_.max_error <= tau ? 1 : 0);
  }

  const sim::SceneSpec& scene_;
  Eigen::Isometry3d camera_pose_;
  Policy& policy_;
  Executor& executor_;
  const EpisodeParams& p_;
  Rng& rng_;
  int K_;
  sim::World world_;
  std::vector<int> world_ids_;
  Rng noise_rng_, pose_rng_;
  PerceivedTarget target_;
  PerceivedTable table_;  // the planner's table; its frame in the world's
  Eigen::Isometry3d table_from_world_ = Eigen::Isometry3d::Identity();
  bool estimated_ = false;  // perception.table estimated: the planner's frame is table_'s
  EpisodeResult res_;
  int h_ = -1, fails_in_row_ = 0;
  std::vector<FailedMove> failed_moves_;  // since the last successful execution
};

}  // namespace

EpisodeResult run_episode(const sim::SceneSpec& scene, const Eigen::Isometry3d& camera_pose,
                          Policy& policy, Executor& executor, const EpisodeParams& params, Rng& rng,
                          const StepObserver& observer) {
  NERP_CHECK(scene.size() >= 1, "run_episode: the scene has no objects");
  NERP_CHECK(
      scene.initial.size() == scene.shapes.size() && scene.target.size() == scene.shapes.size(),
      "run_episode: the scene needs an initial and a target pose for every object");
  NERP_CHECK(!params.thresholds.empty(), "run_episode: no success thresholds");
  return EpisodeRun(scene, camera_pose, policy, executor, params, rng).run(observer);
}

}  // namespace nerp::plan
