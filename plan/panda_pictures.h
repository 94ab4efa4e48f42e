#pragma once
// Pictures of the Panda carrying out a plan (`nerp plan --executor panda`): the scene camera's
// rendered RGB view of the true world with the arm drawn on it. Each link capsule of
// sim::PandaBody::geometry(q, opening) is projected through the camera and drawn as a thick
// round-capped line as wide as its projected diameter, the finger boxes as filled polygons,
// far solids first (no occlusion test against the objects: the arm works above them). The held
// object is rendered at its held pose. Per executed step, frames/step-NN-MMM.png; optionally
// the whole plan as one MJPG video (OpenCV's VideoWriter, where it works).
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "plan/panda_executor.h"
#include "sim/camera.h"
#include "sim/panda_body.h"
#include "sim/scene.h"

namespace nerp::plan {

struct PandaPictureParams {
  int frames_per_step = 20;  // at most this many PNGs per executed step, evenly spaced
  int min_width = 480;       // render at least this wide (the camera scaled up, aspect kept)
  std::string video;         // path of an .avi for the whole plan; "" = none
  double video_fps = 10;
};

// Indices (ascending, distinct, the last one included) of at most `max_frames` of `n` frames,
// evenly spaced. n = 0: none.
std::vector<std::size_t> pick_frames(std::size_t n, int max_frames);

// The arm at one instant drawn into an RGB image of the camera.
//   rgb: (H * W, 3) pixel (v, u) at row v * W + u, as sim::RgbdFrame::rgb; drawn in place.
//   camera_pose: camera -> table frame, OpenCV axes (sim/camera.h).
void draw_arm(const sim::PandaGeometry& arm, const sim::CameraIntrinsics& camera,
              const Eigen::Isometry3d& camera_pose, sim::RgbImage& rgb);

class PandaPictureWriter {
 public:
  // scene: the problem (shapes); camera, camera_pose: the view. frames_dir is created.
  // requires: scene outlives the writer.
  PandaPictureWriter(const sim::SceneSpec& scene, const sim::CameraIntrinsics& camera,
                     const Eigen::Isometry3d& camera_pose, const std::string& frames_dir,
                     const PandaPictureParams& params = {});
  ~PandaPictureWriter();
  PandaPictureWriter(const PandaPictureWriter&) = delete;
  PandaPictureWriter& operator=(const PandaPictureWriter&) = delete;

  // One executed step: frames (the executor's frames() of that execute) of the arm on `robot`'s
  // base (the executor's robot() of that execute) drawn over the world with the objects at
  // `before` (K) until the object is released, at `after` (K) from then on.
  // Writes frames_dir/step-NN-MMM.png (NN = step, MMM = frame) and appends to the video.
  //   throws: nerp::Error naming the file when a PNG cannot be written.
  void write_step(int step, const sim::PandaConfig& robot,
                  const std::vector<Eigen::Isometry3d>& before,
                  const std::vector<Eigen::Isometry3d>& after,
                  const std::vector<PandaFrame>& frames);
  // Closes the video. Called by the destructor too.
  void finish();

  int pngs_written() const;
  int video_frames() const;  // 0 when there is no video (not asked for, or OpenCV cannot)
  const std::string& video_error() const;  // why the video could not be written, or ""

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nerp::plan
