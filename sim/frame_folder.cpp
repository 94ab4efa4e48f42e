#include "sim/frame_folder.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/png.h"

namespace nerp::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kKeys[] = {"width", "height", "fx",          "fy",
                                 "cx",    "cy",     "depth_scale", "T_base_camera"};
constexpr double kMaxDepthScale = 0.1;  // metres per unit: 10 cm steps is no depth camera

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

double number(const json& j, const std::string& file, const std::string& key) {
  NERP_CHECK(j.contains(key), file + ": missing key '" + key + "'");
  const json& v = j.at(key);
  NERP_CHECK(v.is_number(), file + ": " + key + ": expected a number, got " + v.dump());
  const double x = v.get<double>();
  NERP_CHECK(std::isfinite(x), file + ": " + key + ": expected a finite number, got " + num(x));
  return x;
}

int pixels(const json& j, const std::string& file, const std::string& key) {
  const double x = number(j, file, key);
  NERP_CHECK(
      x == std::floor(x) && x >= 1 && x <= 16384,
      file + ": " + key + ": expected a whole number of pixels in [1, 16384], got " + num(x));
  return static_cast<int>(x);
}

// T_base_camera: 16 numbers row-major or 4 rows of 4; a rigid transform.
}  // namespace

Eigen::Isometry3d rigid_from_json(const json& j, const std::string& key) {
  std::vector<double> m;
  NERP_CHECK(j.is_array(), key + ": expected 16 numbers (row-major) or 4 rows of 4");
  for (const json& e : j) {
    if (e.is_array())
      for (const json& x : e) {
        NERP_CHECK(x.is_number(), key + ": expected numbers, got " + x.dump());
        m.push_back(x.get<double>());
      }
    else {
      NERP_CHECK(e.is_number(), key + ": expected numbers, got " + e.dump());
      m.push_back(e.get<double>());
    }
  }
  NERP_CHECK(m.size() == 16 && (j.size() == 16 || j.size() == 4),
             key + ": expected 16 numbers (row-major) or 4 rows of 4, got " +
                 std::to_string(m.size()) + " numbers");
  Eigen::Matrix4d t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  NERP_CHECK(t.allFinite(), key + ": expected finite numbers");
  const Eigen::Matrix3d rot = t.topLeftCorner<3, 3>();
  const double off = (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  NERP_CHECK(off <= 1e-4 && rot.determinant() > 0,
             key + ": not a rigid transform (its rotation part is " +
                 (off > 1e-4 ? "not orthonormal: |R^T R - I| = " + num(off)
                             : "a reflection: det R = " + num(rot.determinant())) +
                 ")");
  NERP_CHECK((t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= 1e-9,
             key + ": last row must be 0 0 0 1");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rot;
  pose.translation() = t.topRightCorner<3, 1>();
  return pose;
}

namespace {

void check_size(const PngImage& img, const CameraIntrinsics& c, const std::string& path,
                const std::string& camera_file) {
  NERP_CHECK(img.cols == c.width && img.rows == c.height,
             path + ": " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                 " pixels, but " + camera_file + " says " + std::to_string(c.width) + " x " +
                 std::to_string(c.height));
}

}  // namespace

CameraFrame camera_of(const nlohmann::json& j, const std::string& camera_file) {
  NERP_CHECK(j.is_object(), camera_file + ": expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    std::string expected;
    for (const char* k : kKeys) {
      known = known || key == k;
      expected += (expected.empty() ? "" : ", ") + std::string(k);
    }
    NERP_CHECK(known, camera_file + ": unknown key '" + key + "' (expected " + expected + ")");
  }
  CameraFrame f;
  f.intrinsics.width = pixels(j, camera_file, "width");
  f.intrinsics.height = pixels(j, camera_file, "height");
  f.intrinsics.fx = number(j, camera_file, "fx");
  f.intrinsics.fy = number(j, camera_file, "fy");
  f.intrinsics.cx = number(j, camera_file, "cx");
  f.intrinsics.cy = number(j, camera_file, "cy");
  try {
    f.intrinsics.validate();
  } catch (const Error& e) {
    throw Error(camera_file + ": " + e.what());
  }
  f.depth_scale = number(j, camera_file, "depth_scale");
  NERP_CHECK(f.depth_scale > 0 && f.depth_scale <= kMaxDepthScale,
             camera_file + ": depth_scale: expected metres per unit in (0, 0.1], got " +
                 num(f.depth_scale));
  if (j.contains("T_base_camera"))
    f.base_from_camera = rigid_from_json(j.at("T_base_camera"), camera_file + ": T_base_camera");
  return f;
}

void set_depth(CameraFrame& f, const std::uint16_t* samples, const std::string& depth_file) {
  const Index n = static_cast<Index>(f.intrinsics.width) * f.intrinsics.height;
  f.depth.resize(f.intrinsics.height, f.intrinsics.width);
  Index readings = 0;
  for (Index p = 0; p < n; ++p) {
    const std::uint16_t v = samples[p];
    f.depth.data()[p] = static_cast<float>(v * f.depth_scale);
    readings += v > 0;
  }
  NERP_CHECK(readings > 0, depth_file + ": no depth reading (every pixel is 0)");
}

RgbdFrame CameraFrame::to_rgbd() const {
  RgbdFrame f;
  f.width = intrinsics.width;
  f.height = intrinsics.height;
  f.intrinsics = intrinsics;
  f.camera_pose = base_from_camera.value_or(Eigen::Isometry3d::Identity());
  f.depth = depth;
  f.rgb = rgb;
  f.instance = MatT<std::int32_t>::Constant(depth.rows(), depth.cols(), -1);
  return f;
}

CameraFrame read_frame_folder(const std::string& dir) {
  NERP_CHECK(fs::is_directory(dir), dir + ": not a frame folder (no such directory)");
  FrameFiles files;
  files.camera_name = (fs::path(dir) / "camera.json").string();
  files.color_name = (fs::path(dir) / "color.png").string();
  files.depth_name = (fs::path(dir) / "depth.png").string();
  for (const std::string* f : {&files.camera_name, &files.color_name, &files.depth_name})
    NERP_CHECK(fs::is_regular_file(*f), *f + ": no such file");
  files.camera_json = read_file(files.camera_name);
  files.color_png = read_file(files.color_name);
  files.depth_png = read_file(files.depth_name);
  return parse_frame(files);
}

CameraFrame parse_frame(const FrameFiles& files) {
  const std::string& camera_file = files.camera_name;
  json j;
  try {
    j = json::parse(files.camera_json);
  } catch (const json::parse_error& e) {
    throw Error(camera_file + ": not valid JSON (" + e.what() + ")");
  }
  NERP_CHECK(j.is_object(), camera_file + ": expected a JSON object");
  CameraFrame f = camera_of(j, camera_file);
  const std::string& color_file = files.color_name;
  const PngImage color = decode_png(files.color_png, color_file);
  NERP_CHECK(color.bits == 8 && (color.channels == 3 || color.channels == 4),
             color_file + ": expected 8-bit RGB, got " + std::to_string(color.bits) + "-bit with " +
                 std::to_string(color.channels) + " channel(s)");
  check_size(color, f.intrinsics, color_file, camera_file);
  const std::string& depth_file = files.depth_name;
  const PngImage depth = decode_png(files.depth_png, depth_file);
  NERP_CHECK(depth.bits == 16 && depth.channels == 1,
             depth_file + ": expected 16-bit single-channel depth, got " +
                 std::to_string(depth.bits) + "-bit with " + std::to_string(depth.channels) +
                 " channel(s)");
  check_size(depth, f.intrinsics, depth_file, camera_file);

  const Index n = static_cast<Index>(f.intrinsics.width) * f.intrinsics.height;
  f.rgb.resize(n, 3);
  for (Index p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c)  // BGR(A) as decoded -> RGB
      f.rgb(p, c) = color.bytes8[static_cast<std::size_t>(p * color.channels + (2 - c))];
  set_depth(f, depth.samples16.data(), depth_file);
  return f;
}

void write_frame_folder(const std::string& dir, const RgbdFrame& frame,
                        const FrameWriteOptions& o) {
  NERP_CHECK(o.depth_scale > 0 && o.depth_scale <= kMaxDepthScale,
             "frame depth_scale: expected metres per unit in (0, 0.1], got " + num(o.depth_scale));
  const int w = frame.width, h = frame.height;
  NERP_CHECK(w >= 1 && h >= 1 && frame.depth.rows() == h && frame.depth.cols() == w &&
                 frame.rgb.rows() == static_cast<Index>(w) * h,
             dir + ": cannot write a frame of " + std::to_string(w) + " x " + std::to_string(h) +
                 " with depth " + shape_str(frame.depth) + " and rgb " + shape_str(frame.rgb));
  fs::create_directories(dir);
  json cam = {{"width", w},
              {"height", h},
              {"fx", frame.intrinsics.fx},
              {"fy", frame.intrinsics.fy},
              {"cx", frame.intrinsics.cx},
              {"cy", frame.intrinsics.cy},
              {"depth_scale", o.depth_scale}};
  if (o.base_from_camera) {
    const Eigen::Matrix4d t = o.base_from_camera->matrix();
    json rows = json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
    cam["T_base_camera"] = rows;
  }
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(w) * h * 3);
  std::vector<std::uint16_t> units(static_cast<std::size_t>(w) * h);
  for (Index p = 0; p < static_cast<Index>(w) * h; ++p) {
    for (int c = 0; c < 3; ++c) bgr[static_cast<std::size_t>(3 * p + c)] = frame.rgb(p, 2 - c);
    const double z = frame.depth.data()[p];
    const double steps = std::isfinite(z) && z > 0 ? std::round(z / o.depth_scale) : 0.0;
    units[static_cast<std::size_t>(p)] =
        steps >= 1 && steps <= 65535 ? static_cast<std::uint16_t>(steps) : std::uint16_t{0};
  }
  write_png((fs::path(dir) / "color.png").string(), bgr.data(), h, w, 3,
            static_cast<std::size_t>(w) * 3);
  write_png16((fs::path(dir) / "depth.png").string(), units.data(), h, w);
  // camera.json last: a folder with it is complete.
  atomic_write((fs::path(dir) / "camera.json").string(), cam.dump(2) + "\n");
}

}  // namespace nerp::sim
