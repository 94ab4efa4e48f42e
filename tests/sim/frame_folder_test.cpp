#include "sim/frame_folder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/png.h"
#include "sim/scene.h"
#include "support/test_util.h"

namespace nerp::sim {
namespace {

// A small rendered frame of a box and a cylinder on a table, camera above and to the side.
RgbdFrame rendered_frame() {
  World world(TableSpec{0.8, 0.6, 0.04});
  world.add(make_shape(ShapeFamily::kBox, {0.08, 0.06, 0.1}), PlanarPose{-0.1, 0.0, 0.2});
  world.add(make_shape(ShapeFamily::kCylinder, {0.035, 0.09}), PlanarPose{0.12, 0.05, 0});
  CameraIntrinsics c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 150;
  c.cx = 79.5;
  c.cy = 59.5;
  const RayCastCamera cam(c, RayCastCamera::look_at({0.5, -0.4, 0.7}, {0, 0, 0}));
  return cam.render(world);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

nlohmann::json camera_json(const std::string& dir) {
  std::ifstream in(dir + "/camera.json");
  return nlohmann::json::parse(in);
}

TEST(FrameFolder, RoundTripKeepsColourExactlyAndDepthToItsQuantisation) {
  test::ScratchDir dir;
  const RgbdFrame f = rendered_frame();
  Eigen::Isometry3d pose = f.camera_pose;
  FrameWriteOptions o;
  o.depth_scale = 0.00025;
  o.base_from_camera = pose;
  write_frame_folder(dir.file("frame"), f, o);
  const CameraFrame back = read_frame_folder(dir.file("frame"));
  EXPECT_EQ(back.intrinsics.width, 160);
  EXPECT_EQ(back.intrinsics.height, 120);
  EXPECT_DOUBLE_EQ(back.intrinsics.fx, 150);
  EXPECT_DOUBLE_EQ(back.intrinsics.cy, 59.5);
  EXPECT_DOUBLE_EQ(back.depth_scale, 0.00025);
  EXPECT_TRUE(back.rgb == f.rgb);
  ASSERT_TRUE(back.base_from_camera.has_value());
  EXPECT_TRUE(back.base_from_camera->matrix().isApprox(pose.matrix(), 1e-12));
  double worst = 0;
  int seen = 0;
  for (Index i = 0; i < f.depth.size(); ++i) {
    const float z = f.depth.data()[i], r = back.depth.data()[i];
    EXPECT_EQ(z > 0, r > 0) << "pixel " << i;
    if (z > 0) worst = std::max(worst, std::abs(static_cast<double>(z) - r)), ++seen;
  }
  EXPECT_GT(seen, 1000);
  EXPECT_LE(worst, 0.5 * 0.00025 + 1e-6);  // rounding to the nearest step
  EXPECT_GT(worst, 0.0);                   // and it did quantise
  // As a renderer frame: the same cloud positions (to the quantisation), ids unknown.
  const RgbdFrame r = back.to_rgbd();
  EXPECT_TRUE(r.camera_pose.matrix().isApprox(pose.matrix(), 1e-12));
  EXPECT_EQ(r.instance.maxCoeff(), -1);
  EXPECT_EQ(frame_to_cloud(r).points.rows(), frame_to_cloud(f).points.rows());
  // Without a pose the frame is the camera's own.
  write_frame_folder(dir.file("bare"), f, FrameWriteOptions{});
  EXPECT_FALSE(read_frame_folder(dir.file("bare")).base_from_camera.has_value());
  EXPECT_FALSE(camera_json(dir.file("bare")).contains("T_base_camera"));
}

TEST(FrameFolder, BadFramesNameTheFileAndWhatIsWrong) {
  test::ScratchDir dir;
  const RgbdFrame f = rendered_frame();
  const std::string good = dir.file("good");
  write_frame_folder(good, f, FrameWriteOptions{});
  auto variant = [&](const std::string& name) {
    const std::string d = dir.file(name);
    std::filesystem::copy(good, d, std::filesystem::copy_options::recursive);
    return d;
  };
  auto with_camera = [&](const std::string& name, const auto& edit) {
    const std::string d = variant(name);
    nlohmann::json j = camera_json(d);
    edit(j);
    write_text(d + "/camera.json", j.dump());
    return d;
  };
  EXPECT_ERROR_HAS(read_frame_folder(dir.file("none")), "none", "no such directory");
  {
    const std::string d = variant("no_depth");
    std::filesystem::remove(d + "/depth.png");
    EXPECT_ERROR_HAS(read_frame_folder(d), "no_depth/depth.png", "no such file");
  }
  {
    const std::string d = variant("garbage_png");
    write_text(d + "/color.png", "not a png at all");
    EXPECT_ERROR_HAS(read_frame_folder(d), "garbage_png/color.png", "not a readable PNG");
  }
  {
    const std::string d = variant("bad_json");
    write_text(d + "/camera.json", "{\"width\": 160, \"fx\": NaN}");
    EXPECT_ERROR_HAS(read_frame_folder(d), "bad_json/camera.json", "not valid JSON");
  }
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("nan_string", [](auto& j) { j["fx"] = "nan"; })),
                   "nan_string/camera.json", "fx", "expected a number");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("size",
                                                 [](auto& j) {
                                                   j["width"] = 320;
                                                   j["cx"] = 159.5;
                                                 })),
                   "size/color.png", "160 x 120 pixels", "says 320 x 120");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("missing", [](auto& j) { j.erase("fy"); })),
                   "missing/camera.json", "missing key 'fy'");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("typo", [](auto& j) { j["depth_scal"] = 1; })),
                   "typo/camera.json", "unknown key 'depth_scal'");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("scale", [](auto& j) { j["depth_scale"] = 0; })),
                   "scale/camera.json", "depth_scale", "(0, 0.1]");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("focal", [](auto& j) { j["fx"] = 1e300; })),
                   "focal/camera.json", "fx");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera("skew",
                                                 [](auto& j) {
                                                   j["T_base_camera"] = {1, 0.2, 0, 0, 0, 1, 0, 0,
                                                                         0, 0,   1, 0, 0, 0, 0, 1};
                                                 })),
                   "skew/camera.json", "T_base_camera", "not a rigid transform", "not orthonormal");
  EXPECT_ERROR_HAS(
      read_frame_folder(with_camera(
          "mirror",
          [](auto& j) { j["T_base_camera"] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; })),
      "mirror/camera.json", "reflection");
  EXPECT_ERROR_HAS(read_frame_folder(with_camera(
                       "short", [](auto& j) { j["T_base_camera"] = {1, 0, 0, 0, 1, 0}; })),
                   "short/camera.json", "T_base_camera", "got 6 numbers");
  {
    const std::string d = variant("zeros");
    std::vector<std::uint16_t> zeros(160 * 120, 0);
    write_png16(d + "/depth.png", zeros.data(), 120, 160);
    EXPECT_ERROR_HAS(read_frame_folder(d), "zeros/depth.png", "no depth reading");
  }
  {
    const std::string d = variant("depth8");
    std::vector<std::uint8_t> grey(160 * 120, 7);
    write_png(d + "/depth.png", grey.data(), 120, 160, 1, 160);
    EXPECT_ERROR_HAS(read_frame_folder(d), "depth8/depth.png", "expected 16-bit");
  }
  EXPECT_ERROR_HAS(write_frame_folder(dir.file("w"), f, FrameWriteOptions{-1, std::nullopt}),
                   "depth_scale");
}

// An upload (nerp serve): the same frame from the files' bytes, errors naming the request part.
TEST(FrameFolder, FramesFromBytesAreTheFolderFramesAndNameTheirParts) {
  test::ScratchDir dir;
  FrameWriteOptions o;
  o.base_from_camera = rendered_frame().camera_pose;
  write_frame_folder(dir.file("frame"), rendered_frame(), o);
  FrameFiles files;
  files.camera_json = read_file(dir.file("frame") + "/camera.json");
  files.color_png = read_file(dir.file("frame") + "/color.png");
  files.depth_png = read_file(dir.file("frame") + "/depth.png");
  files.camera_name = "request part 'camera'";
  files.color_name = "request part 'color'";
  files.depth_name = "request part 'depth'";
  const CameraFrame a = read_frame_folder(dir.file("frame")), b = parse_frame(files);
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_TRUE(b.base_from_camera->isApprox(*a.base_from_camera, 0));
  FrameFiles bad = files;
  bad.depth_png = "not a png";
  EXPECT_ERROR_HAS(parse_frame(bad), "request part 'depth'", "not a readable PNG");
  bad = files;
  bad.color_png = files.depth_png;
  EXPECT_ERROR_HAS(parse_frame(bad), "request part 'color'", "expected 8-bit RGB");
  bad = files;
  bad.camera_json = "{\"width\": 160";
  EXPECT_ERROR_HAS(parse_frame(bad), "request part 'camera'", "not valid JSON");
  bad = files;
  bad.depth_png.clear();
  EXPECT_ERROR_HAS(parse_frame(bad), "request part 'depth'");
}

}  // namespace
}  // namespace nerp::sim
