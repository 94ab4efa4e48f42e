#pragma once
// Pictures of a dataset problem for people: the camera's RGB, depth and instance-mask images
// (PNG), and a top-down drawing of the initial and target arrangements with the expert's moves
// as arrows (the idea of the paper's Fig. 3 and 4).
#include <string>

#include "sim/camera.h"
#include "sim/dataset_problem.h"

namespace nerp::sim {

// <prefix>_rgb.png, <prefix>_depth.png (turbo colour map, near = red... far = blue, no return =
// black, range printed in the corner) and <prefix>_mask.png (one colour per instance id,
// table grey, nothing black).
//   throws: nerp::Error naming the file when it cannot be written.
void write_frame_pngs(const RgbdFrame& frame, const std::string& prefix);

// Top-down view: left panel the initial arrangement (filled footprints) with the target ones
// outlined and the expert's moves as numbered arrows (goal moves green, storage moves orange);
// right panel the target arrangement. pixels_per_metre sets the scale.
//   throws: nerp::Error naming the file when it cannot be written.
void write_top_down_png(const Problem& problem, const std::string& path,
                        double pixels_per_metre = 900);

}  // namespace nerp::sim
