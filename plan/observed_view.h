#pragma once
// One camera view of a simulated world as perception sees it: the ray-cast RGB-D frame
// back-projected into the table frame (graph::ObservedCloud), table points included so that
// `pcl` segmentation has a plane to remove. The renderer's instance ids ride along for oracle
// segmentation, oracle alignment and scoring; perception-based planners do not read them.
#include <Eigen/Geometry>

#include "core/rng.h"
#include "graph/observed_cloud.h"
#include "sim/camera.h"
#include "sim/world.h"

namespace nerp::plan {

struct ViewParams {
  sim::CameraIntrinsics camera;  // full-resolution intrinsics (configs: camera.*)
  double render_scale = 0.5;     // rendered at camera.width/height times this (datagen's default)
  sim::RenderParams render;      // lighting and depth noise
};

// requires: params.render_scale in (0, 1]; noise_rng non-null when params.render.noise is on.
// ensures: cloud.points (N, 3) table frame, cloud.rgb (N, 3) in [0, 1], cloud.ids (N) World ids
//          (0 = table); N may be 0 if the camera sees nothing (graph::validate then rejects it).
graph::ObservedCloud render_view(const sim::World& world, const Eigen::Isometry3d& camera_pose,
                                 const ViewParams& params, Rng* noise_rng);

}  // namespace nerp::plan
