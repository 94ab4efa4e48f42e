#pragma once
// A pinhole RGB-D camera that ray-casts the world exactly (sim/ray_intersect.h): depth, instance
// ids, Lambert-shaded RGB, optional depth noise, and the point cloud in the table frame.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

#include "core/config.h"
#include "core/rng.h"
#include "core/tensor.h"
#include "sim/scene_sampler.h"
#include "sim/world.h"

namespace nerp::sim {

struct CameraIntrinsics {
  // Close to a RealSense L515 colour/depth stream at 640x480.
  int width = 640, height = 480;
  double fx = 600, fy = 600, cx = 319.5, cy = 239.5;

  // Keys as the fields (a config's `camera` section); absent keys keep `defaults`. The ranges
  // are validate()'s. Throws nerp::Error "<file>: <section>: ..." naming the key.
  static CameraIntrinsics from_config(const Config& camera, const CameraIntrinsics& defaults);
  // width, height in [1, 16384] pixels; fx, fy the focal lengths of a 5 to 170 degree field of
  // view over width, height; cx, cy finite, within one image size of the image. Throws
  // nerp::Error naming the field, the range and the value.
  void validate() const;
  // The same camera at a lower resolution (factor in (0, 1]): datagen may render smaller.
  CameraIntrinsics scaled(double factor) const;
};

// Where random cameras are put: on a sphere around a point near the table centre, looking at it.
struct CameraPoseRanges {
  Range distance{0.7, 1.1};      // metres from the look-at point
  Range elevation_deg{40, 75};   // above the table plane
  Range azimuth_deg{-180, 180};  // about the table's z axis, from +x
  double look_at_jitter = 0.05;  // look-at point uniform in +-this (x, y), metres

  // Keys distance, elevation_deg, azimuth_deg ([lo, hi] each) and look_at_jitter of a
  // `camera` section; absent keys keep `defaults`. Throws nerp::Error naming file and key.
  static CameraPoseRanges from_config(const Config& camera, const CameraPoseRanges& defaults);
};

struct DepthNoise {
  double sigma_const = 0;  // metres
  double sigma_quad = 0;   // metres per metre^2 of depth (structured-light style growth)
  double dropout = 0;      // probability that a pixel returns no depth
  // Depth rounded to multiples of this after the noise (metres; 0 = none): a camera's depth
  // image step (0.00025 an L515's, 0.001 a D400's at its default depth unit). Not random.
  double quantisation = 0;
  bool enabled() const { return sigma_const > 0 || sigma_quad > 0 || dropout > 0; }

  // Keys as the fields, each in [0, 1], of a `camera.noise` section (absent: 0, no noise).
  static DepthNoise from_config(const Config& noise);
};

struct RenderParams {
  Eigen::Vector3f table_color{0.55f, 0.52f, 0.48f};
  Eigen::Vector3d light_dir{0.3, 0.2, 1.0};  // towards the light, table frame (normalised)
  double ambient = 0.3;                      // share of the colour seen unlit
  double max_range = 5.0;                    // metres of depth beyond which nothing is seen
  DepthNoise noise;
};

using RgbImage = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct RgbdFrame {
  int width = 0, height = 0;
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // camera -> table frame
  CameraIntrinsics intrinsics;
  MatT<float> depth;            // (H, W) camera-frame z in metres; 0 = no return
  MatT<std::int32_t> instance;  // (H, W) World id seen; 0 = table, -1 = nothing
  RgbImage rgb;                 // (H * W, 3) pixel (v, u) at row v * W + u
};

struct PointCloud {
  Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> points;  // (P, 3) table frame
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1> ids;               // (P) instance ids
  RgbImage rgb;                                                     // (P, 3)
};

class RayCastCamera {
 public:
  // pose: camera -> table frame, OpenCV axes (x right, y down, z forward).
  RayCastCamera(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& pose);

  // Camera at `eye` looking at `target` with the image's up roughly along +z of the table.
  static Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);
  static Eigen::Isometry3d sample_pose(const CameraPoseRanges& ranges, Rng& rng);

  // Ray-casts every pixel. noise_rng is required when params.noise is enabled.
  RgbdFrame render(const World& world, const RenderParams& params = {},
                   Rng* noise_rng = nullptr) const;

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const Eigen::Isometry3d& pose() const { return pose_; }

 private:
  CameraIntrinsics intrinsics_;
  Eigen::Isometry3d pose_;
};

// Back-projects the pixels with depth into the table frame; include_table = false drops the
// table's points (instance 0). A depth that is not finite and > 0 is no return.
PointCloud frame_to_cloud(const RgbdFrame& frame, bool include_table = true);

}  // namespace nerp::sim
