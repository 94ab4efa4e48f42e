#pragma once
// What `nerp render` writes for one dataset problem: re-rendered RGB / depth / mask PNGs of its
// initial and target views (from the stored camera poses), the stored object clouds as PLY, and
// the top-down picture of the expert's solution.
#include <string>
#include <vector>

#include "sim/camera.h"
#include "sim/dataset_problem.h"

namespace nerp::sim {

struct RenderProblemOptions {
  CameraIntrinsics camera;  // the dataset's (as rendered by datagen)
  int upscale = 1;          // render the PNGs this many times larger (same field of view)
  bool all_steps = false;   // also the clouds seen after every expert step
};

// The camera `k` times larger in each direction, same field of view. requires: k >= 1.
CameraIntrinsics upscaled(const CameraIntrinsics& camera, int k);

// Writes into out_dir (created if needed) and returns the file names written, in order.
//   throws: nerp::Error naming a file that cannot be written.
std::vector<std::string> render_problem(const Problem& problem, const RenderProblemOptions& opts,
                                        const std::string& out_dir);

}  // namespace nerp::sim
