// Planning from camera frames (plan/frame_session.h): the session state's file format, the
// loop's bookkeeping and its errors, and a closed loop with the shipped networks on simulated
// frames that go through frame folders, as a real camera's would.
#include "plan/frame_session.h"

#include <gtest/gtest.h>

#include <lzf.h>
#include <cstring>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "plan/plan_settings.h"
#include "plan/teleport_executor.h"
#include "plan_test_util.h"
#include "sim/frame_folder.h"
#include "sim/shape.h"
#include "support/test_util.h"

namespace nerp::plan {
namespace {

std::string source(const std::string& rel) {
  return std::string(NERP_SOURCE_DIR) + "/" + rel;
}

TEST(SessionState, RoundTripsThroughJson) {
  SessionState s;
  s.seed = 7;
  s.decisions = 3;
  s.horizon = 6;
  s.horizon_left = 4;
  s.actions = 2;
  s.failed_in_row = 1;
  s.pending = FailedMove{Vec3(0.1f, 0.2f, 0.03f), Vec3(-0.1f, 0.0f, 0.03f)};
  s.failed_moves.push_back({Vec3(0.0f, 0.1f, 0.0f), Vec3(0.2f, 0.1f, 0.0f)});
  PerceivedTable t;
  t.spec.size_x = 0.9;
  t.spec.size_y = 0.55;
  t.inliers = 1234;
  t.frame_from_table = Eigen::Translation3d(0.1, -0.2, 0.9) *
                       Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 0.5, 0.2).normalized());
  s.table = t;
  s.target = "ab12";
  const SessionState r = SessionState::from_json(s.to_json(), "state.json");
  EXPECT_EQ(r.target, "ab12");
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.decisions, 3);
  EXPECT_EQ(r.horizon, 6);
  EXPECT_EQ(r.horizon_left, 4);
  EXPECT_EQ(r.actions, 2);
  EXPECT_EQ(r.failed_in_row, 1);
  ASSERT_TRUE(r.pending);
  EXPECT_EQ(r.pending->to, s.pending->to);
  ASSERT_EQ(r.failed_moves.size(), 1u);
  EXPECT_EQ(r.failed_moves[0].from, s.failed_moves[0].from);
  ASSERT_TRUE(r.table);
  EXPECT_DOUBLE_EQ(r.table->spec.size_y, 0.55);
  EXPECT_TRUE(r.table->frame_from_table.isApprox(t.frame_from_table, 1e-12));
}

TEST(SessionState, BadFilesNameTheKey) {
  SessionState s;
  s.table = PerceivedTable{};
  const nlohmann::json good = s.to_json();
  EXPECT_ERROR_HAS(SessionState::from_json(nlohmann::json::object(), "s.json"), "s.json",
                   "nerp-session-state/1");
  nlohmann::json j = good;
  j.erase("horizon_left");
  EXPECT_ERROR_HAS(SessionState::from_json(j, "s.json"), "s.json", "horizon_left");
  j = good;
  j["failed_moves"] = {{{"from", {0, 0}}, {"to", {0, 0, 0}}}};
  EXPECT_ERROR_HAS(SessionState::from_json(j, "s.json"), "failed_moves[0].from");
  j = good;
  j["table"]["T_camera_table"][0] = 2.0;  // a scaled rotation
  EXPECT_ERROR_HAS(SessionState::from_json(j, "s.json"), "T_camera_table", "rigid");
  j = good;
  j["pending"] = "yes";
  EXPECT_ERROR_HAS(SessionState::from_json(j, "s.json"), "pending");
}

TEST(LastExecution, ParsesTheThreeReports) {
  EXPECT_EQ(parse_last_execution("ok", "x"), LastExecution::kOk);
  EXPECT_EQ(parse_last_execution("failed", "x"), LastExecution::kFailed);
  EXPECT_EQ(parse_last_execution("none", "x"), LastExecution::kNone);
  EXPECT_ERROR_HAS(parse_last_execution("success", "--last-execution"), "--last-execution",
                   "success", "ok, failed or none");
}

// A small simulated robot cell: a scene, a camera above the table, frames written and read
// back through frame folders (T_base_camera = the camera pose, base = the true table frame).
class FrameLoop : public ::testing::Test {
 protected:
  FrameLoop()
      : scene_(test::make_scene({{-0.15, 0.0, 0.0}, {0.15, 0.05, 0.0}},
                                {{-0.05, 0.17, 0.0}, {0.2, -0.15, 0.0}})),
        world_(sim::build_world(scene_, scene_.initial)) {}

  sim::CameraFrame frame(const sim::World& w, const std::string& name,
                         bool with_pose = true) const {
    // A 640 x 480 camera, as a RealSense gives: perceived at every 2nd pixel (stride_for).
    const sim::RayCastCamera camera(sim::CameraIntrinsics{}, test::test_camera());
    sim::FrameWriteOptions o;
    if (with_pose) o.base_from_camera = test::test_camera();
    sim::write_frame_folder(dir_.file(name), camera.render(w), o);
    return sim::read_frame_folder(dir_.file(name));
  }
  sim::CameraFrame target_frame(bool with_pose = true) const {
    return frame(sim::build_world(scene_, scene_.target), "target", with_pose);
  }
  static PlanSettings settings() {
    return PlanSettings::load(source("configs/plan/nerp.yaml"), {});
  }
  static FramePlanner planner(const PlanSettings& s = settings()) {
    return FramePlanner(source("models/default/core"), source("models/default/collision"), s);
  }
  // The scene object nearest to a base-frame position (what a robot's grasp would take).
  int object_at(const Eigen::Vector3d& p) const {
    int best = 0;
    for (int k = 1; k < scene_.size(); ++k)
      if ((world_.pose(k + 1).translation() - p).head<2>().norm() <
          (world_.pose(best + 1).translation() - p).head<2>().norm())
        best = k;
    return best;
  }
  double max_error() const {
    double e = 0;
    for (int k = 0; k < scene_.size(); ++k)
      e = std::max(e, (world_.pose(k + 1).translation().head<2>() -
                       Eigen::Vector2d(scene_.target[static_cast<std::size_t>(k)].x,
                                       scene_.target[static_cast<std::size_t>(k)].y))
                          .norm());
    return e;
  }

  sim::SceneSpec scene_;
  sim::World world_;
  nerp::test::ScratchDir dir_;
};

// The loop a robot runs, through the public interface only: decide from the frames, carry out
// the move reported in the base frame, report how it went, until the planner stops.
TEST_F(FrameLoop, ShippedNetsSolveTwoFreeGoalsFromFrames) {
  FramePlanner p = planner();
  const FrameTarget target = p.perceive_target(target_frame(), "target");
  EXPECT_NEAR(target.table.spec.size_x, 0.8, 0.01);
  EXPECT_NEAR(target.table.spec.size_y, 0.6, 0.01);
  ASSERT_TRUE(target.base_from_table);
  EXPECT_LT(target.base_from_table->translation().norm(), 0.01);  // base = true table frame
  SessionState state;
  state.seed = 3;
  TeleportExecutor teleport;
  LastExecution last = LastExecution::kNone;
  bool stopped = false;
  for (int step = 0; step < 6 && !stopped; ++step) {
    const FrameAction a =
        p.decide(target, frame(world_, "now-" + std::to_string(step)), "now", state, last);
    EXPECT_EQ(a.decision_index, step);
    if (a.stop()) {
      EXPECT_EQ(a.decision.reason, "every node within the stop tolerance");
      stopped = true;
      break;
    }
    ASSERT_GE(a.decision.node, 0) << a.decision.reason;
    const nlohmann::json j = action_to_json(a, target, p.model_hashes());
    ASSERT_EQ(j["status"], "move");
    ASSERT_TRUE(j["delta"].contains("base"));
    const Eigen::Vector3d from(j["object"]["position"]["base"][0].get<double>(),
                               j["object"]["position"]["base"][1].get<double>(),
                               j["object"]["position"]["base"][2].get<double>());
    const Vec3 delta(j["delta"]["base"][0].get<float>(), j["delta"]["base"][1].get<float>(),
                     j["delta"]["base"][2].get<float>());
    // The reported frames agree: the base-frame δ is the table-frame δ rotated.
    EXPECT_LT((delta.cast<double>() - a.base_from_table->linear() * a.decision.delta.cast<double>())
                  .norm(),
              1e-6);
    ExecutionRequest req;
    req.world_id = object_at(from) + 1;
    req.delta = delta;
    last = teleport.execute(world_, req).ok ? LastExecution::kOk : LastExecution::kFailed;
    EXPECT_EQ(state.pending.has_value(), true);
  }
  EXPECT_TRUE(stopped);
  EXPECT_LT(max_error(), 0.01);
  EXPECT_EQ(state.horizon, 4);  // 2|K|
  EXPECT_EQ(state.horizon_left, state.horizon - state.actions);
}

TEST_F(FrameLoop, TheLoopsBookkeepingAndItsErrors) {
  FramePlanner p = planner();
  const FrameTarget target = p.perceive_target(target_frame(), "target");
  SessionState state;
  EXPECT_ERROR_HAS(p.decide(target, frame(world_, "a"), "a", state, LastExecution::kOk),
                   "a:", "no action is pending");
  const FrameAction first = p.decide(target, frame(world_, "b"), "b", state, LastExecution::kNone);
  ASSERT_FALSE(first.stop());
  ASSERT_TRUE(state.pending);
  EXPECT_ERROR_HAS(p.decide(target, frame(world_, "c"), "c", state, LastExecution::kNone),
                   "has no report");
  // A failure keeps the horizon and is remembered; the planner does not send it again.
  const FailedMove sent = *state.pending;
  const int h = state.horizon_left;
  const FrameAction second =
      p.decide(target, frame(world_, "d"), "d", state, LastExecution::kFailed);
  EXPECT_EQ(state.horizon_left, h);
  ASSERT_EQ(state.failed_moves.size(), 1u);
  EXPECT_EQ(state.failed_moves[0].to, sent.to);
  EXPECT_EQ(state.failed_in_row, 1);
  if (!second.stop() && second.decision.node >= 0 &&
      (state.pending->from - sent.from).head<2>().norm() < 0.02f) {
    EXPECT_GT((state.pending->to - sent.to).head<2>().norm(),
              settings().planner.failed_move_radius - 1e-6);
  }
  // A state made for one target is not used with another.
  SessionState other = state;
  const FrameTarget elsewhere = p.perceive_target(frame(world_, "x"), "x");
  EXPECT_NE(elsewhere.digest, target.digest);
  EXPECT_ERROR_HAS(p.decide(elsewhere, frame(world_, "y"), "y", other, LastExecution::kFailed),
                   "another target frame");
  // Frames with and without T_base_camera do not mix.
  EXPECT_ERROR_HAS(p.decide(target, frame(world_, "e", false), "e", state, LastExecution::kFailed),
                   "e:", "T_base_camera");
}

TEST_F(FrameLoop, FixedCameraWithoutAPoseReportsCameraAndTableFrames) {
  FramePlanner p = planner();
  const FrameTarget target = p.perceive_target(target_frame(false), "target");
  EXPECT_FALSE(target.base_from_table);
  SessionState state;
  const FrameAction a = p.decide(target, frame(world_, "now", false), "now", state, {});
  ASSERT_FALSE(a.stop());
  const nlohmann::json j = action_to_json(a, target, p.model_hashes());
  EXPECT_FALSE(j["delta"].contains("base"));
  EXPECT_TRUE(j["delta"].contains("camera"));
  // The camera-frame δ is the table-frame δ seen from the camera; moved into the true table
  // frame it takes the chosen object to its target (a goal move) or somewhere on the table.
  const Eigen::Vector3d cam(j["delta"]["camera"][0].get<double>(),
                            j["delta"]["camera"][1].get<double>(),
                            j["delta"]["camera"][2].get<double>());
  EXPECT_LT((cam - a.camera_from_table.linear() * a.decision.delta.cast<double>()).norm(), 1e-6);
  const Eigen::Vector3d from(j["object"]["position"]["camera"][0].get<double>(),
                             j["object"]["position"]["camera"][1].get<double>(),
                             j["object"]["position"]["camera"][2].get<double>());
  const Eigen::Vector3d to = test::test_camera() * (from + cam);
  const int k = object_at(test::test_camera() * from);
  if (j["move"] == "goal") {
    const sim::PlanarPose& goal = scene_.target[static_cast<std::size_t>(k)];
    EXPECT_LT((to.head<2>() - Eigen::Vector2d(goal.x, goal.y)).norm(), 0.02);
  }
  EXPECT_LT(std::abs(to.x()), 0.4);
  EXPECT_LT(std::abs(to.y()), 0.3);
  EXPECT_LT(std::abs(to.z()), 0.1);
}

TEST(FrameCloud, DecimatedFramesKeepThePointsOfThePixelsTheyKeep) {
  sim::World world(sim::TableSpec{0.8, 0.6, 0.04});
  world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.08, 0.06, 0.1}), sim::PlanarPose{0, 0, 0.3});
  const sim::RayCastCamera camera(sim::CameraIntrinsics{}, test::test_camera());
  nerp::test::ScratchDir dir;
  sim::write_frame_folder(dir.file("f"), camera.render(world), {});
  const sim::CameraFrame full = sim::read_frame_folder(dir.file("f"));
  const sim::CameraFrame half = decimated(full, 2);
  EXPECT_EQ(half.intrinsics.width, 320);
  EXPECT_EQ(half.intrinsics.height, 240);
  EXPECT_DOUBLE_EQ(half.intrinsics.fx, 300);
  EXPECT_DOUBLE_EQ(half.intrinsics.cx, 159.75);
  EXPECT_EQ(half.depth(10, 20), full.depth(20, 40));
  EXPECT_EQ(half.rgb.row(10 * 320 + 20), full.rgb.row(20 * 640 + 40));
  // Pixel (u, v) of the half frame back-projects to the point of pixel (2u, 2v) of the full one.
  const graph::ObservedCloud a = frame_cloud(full), b = frame_cloud(half);
  EXPECT_GT(b.size(), a.size() / 5);
  EXPECT_LT(b.size(), a.size() / 3);
  const auto point_of = [](const sim::CameraFrame& f, int u, int v) {
    const double z = f.depth(v, u);
    return Eigen::Vector3d((u - f.intrinsics.cx) * z / f.intrinsics.fx,
                           (v - f.intrinsics.cy) * z / f.intrinsics.fy, z);
  };
  EXPECT_LT((point_of(half, 100, 80) - point_of(full, 200, 160)).norm(), 1e-9);
  EXPECT_EQ(decimated(full, 1).depth, full.depth);
  EXPECT_ERROR_HAS(decimated(full, 0), "stride");
}

// A rendered image frame, its cloud in the camera frame, and its camera.json without
// depth_scale (a cloud frame does not need it): what the cloud-file tests write and read back.
struct CloudCase {
  sim::CameraFrame img;
  graph::ObservedCloud cloud;
  nlohmann::json cam;
};
CloudCase cloud_case(const nerp::test::ScratchDir& dir) {
  sim::World world(sim::TableSpec{0.8, 0.6, 0.04});
  world.add(sim::make_shape(sim::ShapeFamily::kBox, {0.08, 0.06, 0.1}), sim::PlanarPose{0, 0, 0.3});
  const sim::RayCastCamera camera(sim::CameraIntrinsics{}.scaled(0.5), test::test_camera());
  sim::FrameWriteOptions o;
  o.base_from_camera = test::test_camera();
  sim::write_frame_folder(dir.file("img"), camera.render(world), o);
  CloudCase c;
  c.img = sim::read_frame_folder(dir.file("img"));
  c.cloud = frame_cloud(c.img);
  c.cam = nlohmann::json::parse(read_file(dir.file("img") + "/camera.json"));
  c.cam.erase("depth_scale");
  return c;
}

// Every pixel with a reading in the image frame is back at its depth (and colour) in f.
void expect_same_frame(const CloudCase& c, const sim::CameraFrame& f, bool colour,
                       const std::string& name) {
  ASSERT_EQ(f.depth.rows(), c.img.depth.rows()) << name;
  int same = 0, readings = 0;
  for (Index p = 0; p < c.img.depth.size(); ++p) {
    if (c.img.depth.data()[p] <= 0) continue;
    ++readings;
    same += std::abs(f.depth.data()[p] - c.img.depth.data()[p]) < 1e-5f;
  }
  EXPECT_EQ(same, readings) << name;
  ASSERT_TRUE(f.base_from_camera) << name;
  if (colour) {
    EXPECT_TRUE(f.rgb == c.img.rgb) << name;
  }
}

std::uint8_t byte_of(float unit) {
  return static_cast<std::uint8_t>(std::lround(unit * 255.0f));
}

// A cloud.ply frame (x, y, z in the camera frame) with camera.json's intrinsics is the image
// frame its points came from: every pixel back at its depth and colour.
TEST(FrameCloud, PlyFramesBecomeTheFramesTheirPointsCameFrom) {
  nerp::test::ScratchDir dir;
  const CloudCase c = cloud_case(dir);
  const graph::ObservedCloud& cloud = c.cloud;
  const auto write_ply = [&](const std::string& name, bool binary, bool colour) {
    std::filesystem::create_directories(dir.file(name));
    atomic_write(dir.file(name) + "/camera.json", c.cam.dump());
    std::string out = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                      " 1.0\nelement vertex " + std::to_string(cloud.size()) + "\nproperty " +
                      (binary ? "float" : "double") + " x\nproperty " +
                      (binary ? "float" : "double") + " y\nproperty " +
                      (binary ? "float" : "double") + " z\n" +
                      (colour ? "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                              : "property float nx\n") +
                      "end_header\n";
    for (Index i = 0; i < cloud.size(); ++i) {
      if (binary) {
        for (int k = 0; k < 3; ++k) {
          const float v = cloud.points(i, k);
          out.append(reinterpret_cast<const char*>(&v), sizeof v);
        }
        for (int k = 0; k < 3; ++k) out.push_back(static_cast<char>(byte_of(cloud.rgb(i, k))));
      } else {
        char line[128];
        std::snprintf(line, sizeof line, "%.9g %.9g %.9g 0\n", cloud.points(i, 0),
                      cloud.points(i, 1), cloud.points(i, 2));
        out += line;
      }
    }
    atomic_write(dir.file(name) + "/cloud.ply", out);
  };
  write_ply("bin", true, true);
  write_ply("ascii", false, false);
  expect_same_frame(c, read_frame(dir.file("bin")), true, "bin");
  expect_same_frame(c, read_frame(dir.file("ascii")), false, "ascii");
  // Errors name the file and what is wrong.
  atomic_write(dir.file("bin") + "/cloud.ply",
               "ply\nformat ascii 1.0\nelement vertex 2\n"
               "property float x\nend_header\n1\n2\n");
  EXPECT_ERROR_HAS(read_frame(dir.file("bin")), "cloud.ply", "x, y, z");
  atomic_write(dir.file("bin") + "/cloud.ply", "not a ply file");
  EXPECT_ERROR_HAS(read_frame(dir.file("bin")), "cloud.ply", "not a readable PLY");
  atomic_write(dir.file("bin") + "/cloud.ply",
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n0 0 -1\n");
  EXPECT_ERROR_HAS(read_frame(dir.file("bin")), "cloud.ply", "in front of the camera");
  std::filesystem::remove(dir.file("bin") + "/camera.json");
  EXPECT_ERROR_HAS(read_frame(dir.file("bin")), "camera.json", "intrinsics");
}

// The same with cloud.pcd as PCL writes it (pcl::io::savePCDFile* of a PointXYZRGB cloud, plus
// a field the reader skips): ASCII, binary and binary_compressed (LZF, fields one after
// another), x, y, z as float or double.
TEST(FrameCloud, PcdFramesBecomeTheFramesTheirPointsCameFrom) {
  nerp::test::ScratchDir dir;
  const CloudCase c = cloud_case(dir);
  const graph::ObservedCloud& cloud = c.cloud;
  const auto n = static_cast<std::size_t>(cloud.size());
  const auto packed = [&](Index i) {
    return (std::uint32_t{byte_of(cloud.rgb(i, 0))} << 16) |
           (std::uint32_t{byte_of(cloud.rgb(i, 1))} << 8) | std::uint32_t{byte_of(cloud.rgb(i, 2))};
  };
  const auto header = [&](const std::string& xyz_size, const std::string& data) {
    return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z normal rgb\n"
           "SIZE " +
           xyz_size + " " + xyz_size + " " + xyz_size +
           " 4 4\nTYPE F F F F F\n"
           "COUNT 1 1 1 1 1\nWIDTH " +
           std::to_string(n) +
           "\nHEIGHT 1\n"
           "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
           std::to_string(n) + "\nDATA " + data + "\n";
  };
  const auto put = [](std::string& out, const auto& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  };
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::filesystem::create_directories(dir.file(name));
    atomic_write(dir.file(name) + "/camera.json", c.cam.dump());
    atomic_write(dir.file(name) + "/cloud.pcd", bytes);
  };
  {  // ASCII: the packed colour written as the float whose bits it is (PCL's way)
    std::string out = header("4", "ascii");
    for (Index i = 0; i < cloud.size(); ++i) {
      const std::uint32_t w = packed(i);
      float f;
      std::memcpy(&f, &w, 4);
      char line[160];
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g 0.5 %.9g\n", cloud.points(i, 0),
                    cloud.points(i, 1), cloud.points(i, 2), f);
      out += line;
    }
    write("ascii", out);
  }
  {  // binary, x, y, z as doubles
    std::string out = header("8", "binary");
    for (Index i = 0; i < cloud.size(); ++i) {
      for (int k = 0; k < 3; ++k) put(out, static_cast<double>(cloud.points(i, k)));
      put(out, 0.5f);
      put(out, packed(i));
    }
    write("binary", out);
  }
  {  // binary_compressed: every x, then every y, ..., LZF-compressed behind the two sizes
    std::string fields;
    for (int k = 0; k < 3; ++k)
      for (Index i = 0; i < cloud.size(); ++i) put(fields, cloud.points(i, k));
    for (Index i = 0; i < cloud.size(); ++i) put(fields, 0.5f);
    for (Index i = 0; i < cloud.size(); ++i) put(fields, packed(i));
    std::string z(fields.size() + fields.size() / 16 + 64, '\0');
    const unsigned got = lzf_compress(fields.data(), static_cast<unsigned>(fields.size()), z.data(),
                                      static_cast<unsigned>(z.size()));
    ASSERT_GT(got, 0u);
    std::string out = header("4", "binary_compressed");
    put(out, static_cast<std::uint32_t>(got));
    put(out, static_cast<std::uint32_t>(fields.size()));
    out.append(z.data(), got);
    write("compressed", out);
    // Damaged: the compressed bytes cut short.
    write("cut", out.substr(0, out.size() - got / 2));
  }
  for (const char* name : {"ascii", "binary", "compressed"})
    expect_same_frame(c, read_frame(dir.file(name)), true, name);

  // Errors name the file and what is wrong.
  EXPECT_ERROR_HAS(read_frame(dir.file("cut")), "cloud.pcd", "binary_compressed");
  const std::string cut = header("8", "binary").substr(0);
  write("bad", cut + std::string(40, '\0'));
  EXPECT_ERROR_HAS(read_frame(dir.file("bad")), "cloud.pcd", "bytes");
  struct Bad {
    const char* bytes;
    const char* says[2];  // what the error names besides cloud.pcd
  };
  const Bad bad[] = {
      {"VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 "
       "0\n",
       {"x, y and z", "TYPE F"}},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n",
       {"WIDTH x HEIGHT", "POINTS = 3"}},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA lzma\n", {"DATA", "lzma"}},
      {"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n0 0 1\n", {"SIZE and TYPE", "3"}},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 1\n", {"ends", "point 1 of 2"}},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n0 zero 1\n",
       {"field y", "not a number"}},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 99999999999\nDATA binary\n",
       {"POINTS", "exceeds"}},
      {"hello\n", {"hello", "not a PCD header line"}},
      {"", {"DATA line", "not a PCD file"}},
  };
  for (const Bad& b : bad) {
    write("bad", b.bytes);
    EXPECT_ERROR_HAS(read_frame(dir.file("bad")), "cloud.pcd", b.says[0], b.says[1]);
  }
  // One cloud per frame.
  atomic_write(dir.file("ascii") + "/cloud.ply", "ply\n");
  EXPECT_ERROR_HAS(read_frame(dir.file("ascii")), "both cloud.ply and cloud.pcd");
}

TEST(FramePlanner, RefusesPerceptionThatNeedsInstanceIds) {
  PlanSettings s =
      PlanSettings::load(source("configs/plan/nerp.yaml"), {"episode.perception.alignment=oracle"});
  EXPECT_ERROR_HAS(
      FramePlanner(source("models/default/core"), source("models/default/collision"), s),
      "no instance ids", "episode.perception.alignment");
}

}  // namespace
}  // namespace nerp::plan
