#include "plan/panda_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
// Video needs OpenCV's videoio, which plan/CMakeLists.txt links only when it defines
// NERP_WITH_VIDEOIO; without it the frames are PNGs only and video_error() says so.
#ifdef NERP_WITH_VIDEOIO
#include <opencv2/videoio.hpp>
#endif

#include "core/error.h"
#include "core/png.h"
#include "sim/panda_body.h"

namespace nerp::plan {
namespace {
namespace fs = std::filesystem;

// Greys (the same in RGB and BGR): the Panda's white links with a dark outline, dark fingers.
const cv::Scalar kLink(235, 235, 235), kHand(200, 200, 200), kOutline(60, 60, 60),
    kFinger(70, 70, 70);

struct Projected {
  cv::Point2d px;
  double z = 0;  // camera-frame depth, metres
};

Projected project(const Eigen::Vector3d& p_table, const sim::CameraIntrinsics& c,
                  const Eigen::Isometry3d& table_to_camera) {
  const Eigen::Vector3d p = table_to_camera * p_table;
  const double z = std::max(p.z(), 1e-3);  // behind the camera: clamp, it is drawn off-image
  return {{c.fx * p.x() / z + c.cx, c.fy * p.y() / z + c.cy}, p.z()};
}

// Fixed-point (4 fractional bits) for OpenCV's anti-aliased, sub-pixel drawing.
constexpr int kShift = 4;
cv::Point fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * (1 << kShift))),
          static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

// img: an RGB or BGR 8-bit image of the camera's size (greys only, so either order works).
void draw_arm_mat(const sim::PandaGeometry& g, const sim::CameraIntrinsics& cam,
                  const Eigen::Isometry3d& camera_pose, cv::Mat& img) {
  const Eigen::Isometry3d to_cam = camera_pose.inverse();
  struct Item {
    double depth;
    int solid;  // capsules, then the fingers
  };
  std::vector<Item> items;
  for (int k = 0; k < sim::kPandaCapsuleCount; ++k) {
    const sim::PandaCapsule& c = g.capsules[static_cast<std::size_t>(k)];
    items.push_back({(to_cam * (0.5 * (c.a + c.b))).z(), k});
  }
  for (int f = 0; f < 2; ++f)
    items.push_back({(to_cam * g.fingers[static_cast<std::size_t>(f)].pose.translation()).z(),
                     sim::kPandaCapsuleCount + f});
  // Painter's order: far first, so nearer links cover the ones behind them.
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.depth > b.depth; });
  for (const Item& it : items) {
    if (it.depth <= 0.01) continue;  // at or behind the camera
    if (it.solid < sim::kPandaCapsuleCount) {
      const sim::PandaCapsule& c = g.capsules[static_cast<std::size_t>(it.solid)];
      const Projected a = project(c.a, cam, to_cam), b = project(c.b, cam, to_cam);
      // Width = the projected diameter at the capsule's middle depth.
      const int width =
          std::max(2, static_cast<int>(std::lround(2 * cam.fx * c.radius / it.depth)));
      cv::line(img, fixed(a.px), fixed(b.px), kOutline, width + 2, cv::LINE_AA, kShift);
      cv::line(img, fixed(a.px), fixed(b.px), c.link == 8 ? kHand : kLink, width, cv::LINE_AA,
               kShift);
    } else {
      const sim::PandaBox& box =
          g.fingers[static_cast<std::size_t>(it.solid - sim::kPandaCapsuleCount)];
      std::vector<cv::Point2f> corners, hull;
      for (int s = 0; s < 8; ++s) {
        const Eigen::Vector3d local((s & 1 ? 1 : -1) * box.half.x(),
                                    (s & 2 ? 1 : -1) * box.half.y(),
                                    (s & 4 ? 1 : -1) * box.half.z());
        const Projected p = project(box.pose * local, cam, to_cam);
        corners.emplace_back(static_cast<float>(p.px.x), static_cast<float>(p.px.y));
      }
      cv::convexHull(corners, hull);
      std::vector<cv::Point> poly;
      for (const cv::Point2f& p : hull) poly.push_back(fixed(p));
      cv::fillConvexPoly(img, poly, kFinger, cv::LINE_AA, kShift);
    }
  }
}

sim::CameraIntrinsics at_least(const sim::CameraIntrinsics& c, int min_width) {
  if (c.width >= min_width) return c;
  const double f = static_cast<double>(min_width) / c.width;
  sim::CameraIntrinsics out = c;
  out.width = min_width;
  out.height = static_cast<int>(std::lround(c.height * f));
  out.fx *= f;
  out.fy *= f;
  out.cx = (c.cx + 0.5) * f - 0.5;
  out.cy = (c.cy + 0.5) * f - 0.5;
  return out;
}

}  // namespace

std::vector<std::size_t> pick_frames(std::size_t n, int max_frames) {
  std::vector<std::size_t> out;
  if (n == 0 || max_frames <= 0) return out;
  const std::size_t m = std::min(n, static_cast<std::size_t>(max_frames));
  for (std::size_t k = 0; k < m; ++k) {
    // k-th of m evenly spaced over [0, n - 1], the last frame always included.
    const std::size_t i = m == 1 ? n - 1 : (k * (n - 1) + (m - 1) / 2) / (m - 1);
    if (out.empty() || i > out.back()) out.push_back(i);
  }
  return out;
}

void draw_arm(const sim::PandaGeometry& arm, const sim::CameraIntrinsics& camera,
              const Eigen::Isometry3d& camera_pose, sim::RgbImage& rgb) {
  NERP_CHECK(rgb.rows() == static_cast<Eigen::Index>(camera.width) * camera.height,
             "draw_arm: image has " + std::to_string(rgb.rows()) + " pixels, the camera " +
                 std::to_string(camera.width) + "x" + std::to_string(camera.height));
  // (H * W, 3) row-major bytes are exactly an H x W 3-channel image.
  cv::Mat img(camera.height, camera.width, CV_8UC3, rgb.data());
  draw_arm_mat(arm, camera, camera_pose, img);
}

struct PandaPictureWriter::Impl {
  const sim::SceneSpec* scene = nullptr;
  sim::CameraIntrinsics camera;
  Eigen::Isometry3d camera_pose;
  std::string dir;
  PandaPictureParams params;
  int pngs = 0, video_frames = 0;
#ifdef NERP_WITH_VIDEOIO
  cv::VideoWriter video;
#endif
  bool video_tried = false;
  std::string video_error;

  void to_video(const cv::Mat& bgr) {
    if (params.video.empty()) return;
#ifndef NERP_WITH_VIDEOIO
    (void)bgr;
    video_error = "built without OpenCV videoio (NERP_WITH_VIDEOIO)";
#else
    if (!video_tried) {
      video_tried = true;
      try {
        video.open(params.video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), params.video_fps,
                   bgr.size());
      } catch (const cv::Exception& e) {
        video_error = e.what();
      }
      if (!video.isOpened() && video_error.empty())
        video_error = "OpenCV cannot write MJPG video here";
    }
    if (!video.isOpened()) return;
    video.write(bgr);
    ++video_frames;
#endif
  }
};

PandaPictureWriter::PandaPictureWriter(const sim::SceneSpec& scene,
                                       const sim::CameraIntrinsics& camera,
                                       const Eigen::Isometry3d& camera_pose,
                                       const std::string& frames_dir,
                                       const PandaPictureParams& params)
    : impl_(std::make_unique<Impl>()) {
  impl_->scene = &scene;
  impl_->camera = at_least(camera, params.min_width);
  impl_->camera_pose = camera_pose;
  impl_->dir = frames_dir;
  impl_->params = params;
  fs::create_directories(frames_dir);
}

PandaPictureWriter::~PandaPictureWriter() {
  finish();
}

void PandaPictureWriter::write_step(int step, const sim::PandaConfig& robot,
                                    const std::vector<Eigen::Isometry3d>& before,
                                    const std::vector<Eigen::Isometry3d>& after,
                                    const std::vector<PandaFrame>& frames) {
  Impl& m = *impl_;
  const int K = m.scene->size();
  NERP_CHECK(static_cast<int>(before.size()) == K && static_cast<int>(after.size()) == K,
             "PandaPictureWriter: expected " + std::to_string(K) + " poses before and after");
  // The last frame holding something: from the next one on, the object has been released.
  std::ptrdiff_t last_held = -1;
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (frames[f].held_world_id > 0) last_held = static_cast<std::ptrdiff_t>(f);
  const sim::PandaBody body{sim::PandaKinematics(robot)};
  sim::World world = sim::build_world(*m.scene, m.scene->initial);
  const sim::RayCastCamera camera(m.camera, m.camera_pose);
  int shown = 0;
  for (const std::size_t f : pick_frames(frames.size(), m.params.frames_per_step)) {
    const PandaFrame& fr = frames[f];
    const bool released = last_held >= 0 && static_cast<std::ptrdiff_t>(f) > last_held;
    for (int k = 0; k < K; ++k)
      world.set_pose(k + 1, released ? after[static_cast<std::size_t>(k)]
                                     : before[static_cast<std::size_t>(k)]);
    if (fr.held_world_id > 0 && fr.held_world_id <= K)
      world.set_pose(fr.held_world_id, fr.held_pose);
    sim::RgbdFrame img = camera.render(world);
    draw_arm(body.geometry(fr.q, std::clamp(fr.opening, 0.0, sim::kPandaMaxOpening)), m.camera,
             m.camera_pose, img.rgb);
    cv::Mat rgb(img.height, img.width, CV_8UC3, img.rgb.data()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    char caption[64];
    std::snprintf(caption, sizeof caption, "step %d  frame %zu/%zu", step, f + 1, frames.size());
    int baseline = 0;
    const cv::Size text = cv::getTextSize(caption, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline);
    cv::rectangle(bgr, cv::Rect(4, 4, text.width + 8, 22), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(bgr, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
    char name[48];
    std::snprintf(name, sizeof name, "step-%02d-%03d.png", step, shown++);
    const std::string path = (fs::path(m.dir) / name).string();
    write_png(path, bgr.data, bgr.rows, bgr.cols, bgr.channels(), bgr.step);
    ++m.pngs;
    m.to_video(bgr);
  }
}

void PandaPictureWriter::finish() {
#ifdef NERP_WITH_VIDEOIO
  if (impl_ && impl_->video.isOpened()) impl_->video.release();
#endif
}

int PandaPictureWriter::pngs_written() const {
  return impl_->pngs;
}
int PandaPictureWriter::video_frames() const {
  return impl_->video_frames;
}
const std::string& PandaPictureWriter::video_error() const {
  return impl_->video_error;
}

}  // namespace nerp::plan
