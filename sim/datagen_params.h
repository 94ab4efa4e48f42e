#pragma once
// Everything `nerp datagen` needs to know, read from a datagen config (configs/datagen.yaml):
// the scene sampler, the expert, the camera and the dataset layout.
#include <cstdint>
#include <string>

#include "core/config.h"
#include "sim/camera.h"
#include "sim/expert_planner.h"
#include "sim/scene_sampler.h"

namespace nerp::sim {

struct DatagenParams {
  std::uint64_t seed = 0;
  std::int64_t problems = 7000;  // problems requested (generator indices 0..problems-1)
  SceneSamplerParams scene;
  ExpertParams expert;
  CameraIntrinsics camera;       // as rendered (already scaled by datagen.render_scale)
  CameraIntrinsics full_camera;  // as configured (camera.*), before the scaling
  CameraPoseRanges camera_poses;
  RenderParams render;
  int problems_per_shard = 250;
  int points_per_object = 256;  // every object cloud is resampled to this many points
  // false: one random camera pose per problem for all its views (a fixed camera);
  // true: a new random pose for every view (harder; docs/design.md §8.1).
  bool new_pose_per_observation = false;
  std::string families = "train";  // which family list scenes draw from: train | held_out

  // Number of shards: ceil(problems / problems_per_shard).
  std::int64_t num_shards() const;

  // Reads every key of a datagen config (top level: seed, problems, objects, scene, expert,
  // camera, datagen).
  //   ensures: the returned params are valid (SceneSamplerParams::validate, intrinsics, ranges).
  //   throws:  nerp::Error "<file>: <key>: <problem>" for a wrong type, a value out of range
  //            (negative sizes, reversed ranges) or impossible scenes (more objects than fit).
  //            Unknown keys are left to the caller's Config::check_unknown_keys().
  static DatagenParams from_config(const Config& root);
};

}  // namespace nerp::sim
