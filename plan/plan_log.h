#pragma once
// The JSON record of one planned episode (`nerp plan --out DIR` writes DIR/plan.json): what
// ran (versions, seeds, models, config), the scene, every decision with its proposals, timing
// and execution, the true errors, and the result.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "plan/episode.h"
#include "sim/camera.h"

namespace nerp::plan {

struct PlanLogInfo {
  std::string planner;   // Policy::name()
  std::string executor;  // Executor::name()
  std::string model_dir, collision_dir;
  std::string source;            // "dataset DIR" or "scene FILE"
  std::int64_t problem = -1;     // stored problem index in the dataset, -1 for a scene file
  std::uint64_t seed = 0;        // the episode's Rng seed
  std::string config_yaml;       // the resolved plan config
  sim::CameraIntrinsics camera;  // the views as rendered (a dataset's camera overrides the config)
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // camera -> table frame
  std::vector<nlohmann::json> perception;  // per step: perception_to_json of its observation
};

nlohmann::json decision_to_json(const Decision& d);
// {"perception", "encoder", "proposals", "collision", "goal", "total"}: seconds.
nlohmann::json timing_to_json(const DecisionTiming& t);
nlohmann::json episode_to_json(const EpisodeResult& r, const std::vector<double>& thresholds);
nlohmann::json scene_to_json(const sim::SceneSpec& scene);
// What perception saw: segment sizes, the graph's nodes, node -> object, the unmatched segments.
nlohmann::json perception_to_json(const Perceived& p);

// Writes the whole record atomically (pretty JSON). Throws nerp::Error naming the path.
void write_plan_log(const std::string& path, const PlanLogInfo& info, const sim::SceneSpec& scene,
                    const EpisodeResult& result, const std::vector<double>& thresholds);

}  // namespace nerp::plan
