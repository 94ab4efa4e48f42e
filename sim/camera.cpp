#include "sim/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "sim/ray_scene.h"

namespace nerp::sim {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::uint8_t to_byte(double c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255));
}

}  // namespace

namespace {
constexpr int kMaxPixels = 16384;
// Fields of view a tabletop RGB-D camera can have (an L515 has 70 x 55 degrees): the focal
// lengths follow from them and the image size. Outside, a frame shows nothing useful (1e300
// pixels of focal length sees a point) or is folded over (a FOV near 180 degrees).
constexpr double kMinFovDeg = 5, kMaxFovDeg = 170;

// Focal lengths (pixels) for an image `pixels` wide that give the field-of-view range.
std::pair<double, double> focal_range(int pixels) {
  auto focal = [&](double fov_deg) { return pixels / (2 * std::tan(fov_deg * M_PI / 360)); };
  return {focal(kMaxFovDeg), focal(kMinFovDeg)};
}

void check_focal(const char* key, double f, int pixels) {
  const auto [lo, hi] = focal_range(pixels);
  NERP_CHECK(f >= lo && f <= hi, std::string("camera.") + key + ": expected a focal length in [" +
                                     num(lo) + ", " + num(hi) + "] pixels (a field of view of " +
                                     num(kMinFovDeg) + " to " + num(kMaxFovDeg) + " degrees at " +
                                     std::to_string(pixels) + " pixels), got " + num(f));
}

// The principal point within one image size of the image (a crop may move it outside).
void check_centre(const char* key, double c, int pixels) {
  NERP_CHECK(c >= -pixels && c <= 2.0 * pixels,
             std::string("camera.") + key + ": expected a principal point in [" +
                 std::to_string(-pixels) + ", " + std::to_string(2 * pixels) + "] pixels, got " +
                 num(c));
}
}  // namespace

CameraIntrinsics CameraIntrinsics::from_config(const Config& s, const CameraIntrinsics& defaults) {
  CameraIntrinsics c = defaults;
  c.width = s.get_int("width", c.width, 1, kMaxPixels);
  c.height = s.get_int("height", c.height, 1, kMaxPixels);
  c.fx = s.get_double("fx", c.fx);
  c.fy = s.get_double("fy", c.fy);
  c.cx = s.get_double("cx", c.cx);
  c.cy = s.get_double("cy", c.cy);
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(where(s.file(), s.path()) + ": " + e.what());
  }
  return c;
}

void CameraIntrinsics::validate() const {
  NERP_CHECK(width >= 1 && width <= kMaxPixels && height >= 1 && height <= kMaxPixels,
             "camera.width/height: expected pixel counts in [1, " + std::to_string(kMaxPixels) +
                 "], got " + std::to_string(width) + " x " + std::to_string(height));
  // Comparisons written so that NaN and inf fail them.
  check_focal("fx", fx, width);
  check_focal("fy", fy, height);
  check_centre("cx", cx, width);
  check_centre("cy", cy, height);
}

CameraPoseRanges CameraPoseRanges::from_config(const Config& s, const CameraPoseRanges& defaults) {
  CameraPoseRanges r = defaults;
  r.distance = read_range(s, "distance", r.distance, 1e-3, 100);
  r.elevation_deg = read_range(s, "elevation_deg", r.elevation_deg, 1e-3, 90);
  r.azimuth_deg = read_range(s, "azimuth_deg", r.azimuth_deg, -360, 360);
  r.look_at_jitter = s.get_double("look_at_jitter", r.look_at_jitter, 0, 10);
  return r;
}

DepthNoise DepthNoise::from_config(const Config& s) {
  DepthNoise n;
  n.sigma_const = s.get_double("sigma_const", 0, 0, 1);
  n.sigma_quad = s.get_double("sigma_quad", 0, 0, 1);
  n.dropout = s.get_double("dropout", 0, 0, 1);
  // Read only when given, so that the resolved dumps (and fingerprints) of configs without it
  // hold.
  if (s.has("quantisation")) n.quantisation = s.get_double("quantisation", 0, 0, 0.1);
  return n;
}

CameraIntrinsics CameraIntrinsics::scaled(double f) const {
  NERP_CHECK(f > 0 && f <= 1, "CameraIntrinsics::scaled: factor: expected (0, 1], got " + num(f));
  CameraIntrinsics c = *this;
  c.width = std::max(1, static_cast<int>(std::lround(width * f)));
  c.height = std::max(1, static_cast<int>(std::lround(height * f)));
  // Pixel centres: u = (u' + 0.5) / f - 0.5 keeps the image plane where it was.
  c.fx = fx * c.width / width;
  c.fy = fy * c.height / height;
  c.cx = (cx + 0.5) * c.width / width - 0.5;
  c.cy = (cy + 0.5) * c.height / height - 0.5;
  return c;
}

RayCastCamera::RayCastCamera(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& pose)
    : intrinsics_(intrinsics), pose_(pose) {
  intrinsics_.validate();
}

Eigen::Isometry3d RayCastCamera::look_at(const Eigen::Vector3d& eye,
                                         const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  // Looking straight down: any horizontal "right" will do.
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() << x, y, z;
  p.translation() = eye;
  return p;
}

Eigen::Isometry3d RayCastCamera::sample_pose(const CameraPoseRanges& r, Rng& rng) {
  NERP_CHECK(r.distance.lo > 0 && r.distance.lo <= r.distance.hi,
             "camera.distance: expected 0 < lo <= hi metres, got [" + num(r.distance.lo) + ", " +
                 num(r.distance.hi) + "]");
  NERP_CHECK(r.elevation_deg.lo > 0 && r.elevation_deg.hi <= 90 &&
                 r.elevation_deg.lo <= r.elevation_deg.hi,
             "camera.elevation_deg: expected 0 < lo <= hi <= 90, got [" + num(r.elevation_deg.lo) +
                 ", " + num(r.elevation_deg.hi) + "]");
  const double d = rng.uniform(r.distance.lo, r.distance.hi);
  const double el = rng.uniform(r.elevation_deg.lo, r.elevation_deg.hi) * M_PI / 180;
  const double az = rng.uniform(r.azimuth_deg.lo, r.azimuth_deg.hi) * M_PI / 180;
  const Eigen::Vector3d target(rng.uniform(-r.look_at_jitter, r.look_at_jitter),
                               rng.uniform(-r.look_at_jitter, r.look_at_jitter), 0);
  const Eigen::Vector3d eye =
      target +
      d * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return look_at(eye, target);
}

RgbdFrame RayCastCamera::render(const World& world, const RenderParams& params,
                                Rng* noise_rng) const {
  NERP_CHECK(!params.noise.enabled() || noise_rng != nullptr,
             "RayCastCamera::render: depth noise is enabled but no noise rng was given");
  const CameraIntrinsics& k = intrinsics_;
  const int w = k.width, h = k.height;
  RgbdFrame f;
  f.width = w;
  f.height = h;
  f.camera_pose = pose_;
  f.intrinsics = k;
  f.depth = MatT<float>::Zero(h, w);
  f.instance = MatT<std::int32_t>::Constant(h, w, -1);
  f.rgb = RgbImage::Zero(static_cast<Eigen::Index>(w) * h, 3);

  const RayScene scene(world);
  const Eigen::Matrix3d rot = pose_.linear();
  const Eigen::Vector3d eye = pose_.translation();
  const Eigen::Vector3d light = params.light_dir.normalized();
  SceneHit hit;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // Camera-frame z of the direction is 1, so the ray parameter is the depth itself.
      const Eigen::Vector3d dir = rot * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      if (!scene.cast(eye, dir, params.max_range, hit)) continue;
      const Eigen::Vector3f c = hit.id == 0 ? params.table_color : world.shape(hit.id).color;
      const double shade =
          params.ambient + (1 - params.ambient) * std::max(0.0, hit.normal.dot(light));
      const Eigen::Index px = static_cast<Eigen::Index>(v) * w + u;
      for (int ch = 0; ch < 3; ++ch) f.rgb(px, ch) = to_byte(c[ch] * shade);
      f.depth(v, u) = static_cast<float>(hit.t);
      f.instance(v, u) = hit.id;
    }
  }
  if (params.noise.enabled()) {
    const DepthNoise& n = params.noise;
    for (Eigen::Index i = 0; i < f.depth.size(); ++i) {
      float& z = f.depth.data()[i];
      if (z <= 0) continue;
      if (noise_rng->bernoulli(n.dropout)) {
        z = 0;
        continue;
      }
      z += static_cast<float>((n.sigma_const + n.sigma_quad * z * z) * noise_rng->normal());
      z = std::max(z, 0.0f);
    }
  }
  if (params.noise.quantisation > 0) {
    const double q = params.noise.quantisation;
    for (Eigen::Index i = 0; i < f.depth.size(); ++i) {
      float& z = f.depth.data()[i];
      if (z > 0) z = static_cast<float>(std::round(z / q) * q);
    }
  }
  return f;
}

PointCloud frame_to_cloud(const RgbdFrame& f, bool include_table) {
  const CameraIntrinsics& k = f.intrinsics;
  // One test decides which pixels count and which are written: a NaN or inf depth is no
  // return (a second, different test here once wrote past the end of the buffer).
  auto keep = [&](float z, std::int32_t id) {
    return z > 0 && std::isfinite(z) && (include_table || id != 0);
  };
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < f.depth.size(); ++i)
    count += keep(f.depth.data()[i], f.instance.data()[i]);
  PointCloud c;
  c.points.resize(count, 3);
  c.ids.resize(count);
  c.rgb.resize(count, 3);
  const Eigen::Isometry3f pose = f.camera_pose.cast<float>();
  Eigen::Index j = 0;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const float z = f.depth(v, u);
      const std::int32_t id = f.instance(v, u);
      if (!keep(z, id)) continue;
      const Eigen::Vector3f p(static_cast<float>((u - k.cx) / k.fx) * z,
                              static_cast<float>((v - k.cy) / k.fy) * z, z);
      c.points.row(j) = (pose * p).transpose();
      c.ids(j) = id;
      c.rgb.row(j) = f.rgb.row(static_cast<Eigen::Index>(v) * f.width + u);
      ++j;
    }
  }
  return c;
}

}  // namespace nerp::sim
