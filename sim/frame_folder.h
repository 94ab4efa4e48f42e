#pragma once
// A camera frame folder: what an RGB-D camera gives nerp, as files (docs/design.md §15).
//
//   color.png    8-bit RGB (an RGBA PNG is accepted, its alpha dropped)
//   depth.png    16-bit unsigned, depth = value x depth_scale metres, 0 = no reading (what
//                RealSense tools and ROS depth images store)
//   camera.json  {"width", "height", "fx", "fy", "cx", "cy", "depth_scale", "T_base_camera"}:
//                pinhole intrinsics as in a ROS CameraInfo K matrix; T_base_camera (optional)
//                the 4x4 camera pose in the robot's base frame, row-major (16 numbers or 4
//                rows of 4). Camera axes are OpenCV's: x right, y down, z forward.
//
// Simulated frames (`nerp render --frames`) go through the same files, so that everything that
// plans from a real camera can be tested on them; there the base frame is the table frame.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/camera.h"

namespace nerp::sim {

struct CameraFrame {
  CameraIntrinsics intrinsics;
  double depth_scale = 0.001;                         // metres per depth.png unit
  std::optional<Eigen::Isometry3d> base_from_camera;  // T_base_camera, when given
  MatT<float> depth;                                  // (H, W) metres, 0 = no reading
  RgbImage rgb;                                       // (H * W, 3) pixel (v, u) at v * W + u

  // The frame as the renderer's type: camera_pose = base_from_camera (identity when absent, so
  // clouds come in the camera frame), instance ids unknown (-1 everywhere).
  RgbdFrame to_rgbd() const;
};

// Reads dir/camera.json, dir/color.png and dir/depth.png.
// throws: nerp::Error naming the file (and the key) for a missing file, JSON that does not
//         parse, an unknown or missing key, a value that is not a finite number or is out of
//         range (CameraIntrinsics::validate's ranges; depth_scale in (0, 0.1]), a T_base_camera
//         that is not a rigid transform (rotation orthonormal within 1e-4, determinant +1,
//         last row 0 0 0 1), an unreadable PNG, a PNG of another bit depth or channel count,
//         images whose size differs from camera.json's, or a depth image without one reading.
CameraFrame read_frame_folder(const std::string& dir);

// A frame's three files as bytes (an upload to `nerp serve`), each with the name its errors
// give (a path, or "request part 'depth'").
struct FrameFiles {
  std::string camera_json, color_png, depth_png;
  std::string camera_name = "camera.json", color_name = "color.png", depth_name = "depth.png";
};
// The same checks and errors as read_frame_folder, on bytes in memory.
CameraFrame parse_frame(const FrameFiles& files);

// camera.json's object -> a frame's intrinsics, depth_scale and pose (no images yet), with
// read_frame_folder's checks; `camera_file` names it in errors.
CameraFrame camera_of(const nlohmann::json& camera, const std::string& camera_file);
// A 4x4 rigid transform from JSON (16 numbers row-major, or 4 rows of 4), checked as
// T_base_camera is (orthonormal rotation within 1e-4, det > 0, last row 0 0 0 1).
// throws: nerp::Error "<key>: ..." saying what is wrong.
Eigen::Isometry3d rigid_from_json(const nlohmann::json& j, const std::string& key);
// f.depth (H, W) from depth.png's samples (H * W, row-major) x f.depth_scale.
// throws: nerp::Error "<depth_file>: no depth reading ..." when every sample is 0.
void set_depth(CameraFrame& f, const std::uint16_t* samples, const std::string& depth_file);

// depth_scale in (0, 0.1]: the quantisation step (0.00025 m ~ an L515's, 0.001 m a D400's).
struct FrameWriteOptions {
  double depth_scale = 0.00025;
  std::optional<Eigen::Isometry3d> base_from_camera;  // written as T_base_camera when given
};

// Writes a rendered frame as a frame folder (created if needed; each file atomically). Depth is
// rounded to the nearest depth_scale step; depths beyond 65535 steps become 0 (no reading).
// throws: nerp::Error naming the file that cannot be written or the bad option.
void write_frame_folder(const std::string& dir, const RgbdFrame& frame,
                        const FrameWriteOptions& options);

}  // namespace nerp::sim
