#pragma once
// One rearrangement episode in simulation: the true world starts at the scene's initial poses,
// the target view is rendered once from the target poses, and until the policy stops or the
// horizon is spent: observe (render, perceive), decide, execute. A failed execution gives the
// horizon back (paper IV-C), up to max_failed_executions in a row. Success is judged on the true
// poses at the end.
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "plan/observed_view.h"
#include "plan/policy.h"

namespace nerp::plan {

enum class HorizonMode { kTwiceObjects, kObjectsPlusOne };  // 2|K| (simulation) or |K| + 1

struct EpisodeParams {
  PerceptionParams perception;
  ViewParams view;  // camera intrinsics, render scale, noise
  // false: every view from the problem's camera pose (a fixed camera); true: a new random pose
  // per observation from `poses` (harder; reported separately).
  bool new_pose_per_observation = false;
  sim::CameraPoseRanges poses;
  HorizonMode horizon = HorizonMode::kTwiceObjects;
  int max_failed_executions = 3;  // in a row; then the episode ends
  // What a successful execution makes the policy forget of its failed moves (plan/policy.h).
  FailedMoveForget failed_moves = FailedMoveForget::kOnSuccess;
  std::vector<double> thresholds{0.005, 0.01, 0.02};  // success radii, metres

  // Keys: perception.*, camera.* (as configs/datagen.yaml), render_scale,
  // new_pose_per_observation, horizon (2k|k+1), max_failed_executions,
  // failed_moves (forget_on_success | keep_until_unblocked), thresholds.
  static EpisodeParams from_config(const Config& section);
};

struct EpisodeStep {
  Decision decision;  // world frame (the planner's, moved out of the perceived table frame)
  int object = -1;    // scene object moved (-1: none, e.g. the node had no object under it)
  ExecutionResult execution;
  double true_error = 0;  // after the step: mean over objects of ||true - target position||
  int horizon_left = 0;   // h when the decision was made
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // the view it was made from
};

struct EpisodeResult {
  // Every decision that led to an action attempt, and decisions that found no action (object
  // -1, execution failed with the decision's reason); not the final stop.
  std::vector<EpisodeStep> steps;
  int actions = 0;  // actions attempted (executed or failed): "planning steps"
  int failed_executions = 0;
  std::map<FailureMode, int> failure_modes;  // failed executions by ExecutionResult::mode
  bool stopped_by_policy = false;  // the policy said stop (else: out of budget or failures)
  bool out_of_budget = false;
  std::vector<std::uint8_t> success;  // per thresholds[k]: every object within it of its goal
  double final_error = 0;  // mean over objects of ||true position - target position||, metres
  double max_error = 0;    // max over objects
  std::vector<double> decision_seconds;  // planning time of every decision (incl. perception)
  int horizon = 0;  // the initial budget h (2|K| or |K| + 1, K the segments first seen)
  EndReason end_reason = EndReason::kNone;
  // The table the policy planned on (perception.table): estimated from the target view (its
  // frame in the world's), or the true one (identity frame, inliers 0).
  PerceivedTable table;
  // Estimated table only: max over its two sides of |estimated - true| length (sides sorted by
  // length), metres; -1 with the true table.
  double table_extent_error = -1;
};

// Called after every step (pictures, logs, progress). `world` is the true world after it.
using StepObserver = std::function<void(const EpisodeStep&, const Perceived*, const sim::World&)>;

// (K) each object's distance from its target: its reference point (the mean of its rendering
// mesh's vertices, so that a tipped-over object counts) in `world` (World id k + 1) against the
// same point at scene.target[k], metres. What success is judged on.
std::vector<double> object_errors(const sim::SceneSpec& scene, const sim::World& world);

// requires: scene valid (from a dataset or the scene sampler), params valid.
// ensures: deterministic given rng's state. Throws nerp::Error only on invalid inputs; a policy
//          or perception that finds no objects ends the episode (stopped, not a crash).
EpisodeResult run_episode(const sim::SceneSpec& scene, const Eigen::Isometry3d& camera_pose,
                          Policy& policy, Executor& executor, const EpisodeParams& params, Rng& rng,
                          const StepObserver& observer = {});

}  // namespace nerp::plan
