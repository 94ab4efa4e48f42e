#pragma once
// What `nerp render` writes for one dataset problem: re-rendered RGB / depth / mask PNGs of its
// initial and target views (from the stored camera poses), the stored object clouds as PLY, the
// top-down picture of the expert's solution, and optionally both views as camera frame folders.
#include <string>
#include <vector>

#include "sim/camera.h"
#include "sim/dataset_problem.h"
#include "sim/frame_folder.h"

namespace nerp::sim {

struct RenderProblemOptions {
  CameraIntrinsics camera;  // the dataset's (as rendered by datagen)
  int upscale = 1;          // render the PNGs this many times larger (same field of view)
  bool all_steps = false;   // also the clouds seen after every expert step
  // Also initial/ and target/ as camera frame folders (sim/frame_folder.h), rendered with
  // `noise` (drawn from Rng(noise_seed).split(problem index).split(view)) and quantised to
  // frame.depth_scale; frame.base_from_camera is set to each view's camera pose (base = table).
  bool frames = false;
  FrameWriteOptions frame;
  DepthNoise noise;
  std::uint64_t noise_seed = 0;
};

// The camera `k` times larger in each direction, same field of view. requires: k >= 1.
CameraIntrinsics upscaled(const CameraIntrinsics& camera, int k);

// Writes into out_dir (created if needed) and returns the file names written, in order.
//   throws: nerp::Error naming a file that cannot be written.
std::vector<std::string> render_problem(const Problem& problem, const RenderProblemOptions& opts,
                                        const std::string& out_dir);

}  // namespace nerp::sim
