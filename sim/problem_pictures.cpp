#include "sim/problem_pictures.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "core/png.h"

namespace nerp::sim {
namespace {

void save(const std::string& path, const cv::Mat& img) {
  write_png(path, img.data, img.rows, img.cols, img.channels(), img.step);
}

cv::Scalar bgr(const Eigen::Vector3f& rgb) {
  return cv::Scalar(rgb.z() * 255.0, rgb.y() * 255.0, rgb.x() * 255.0);
}

// Distinct colours for instance ids (BGR).
cv::Vec3b palette(int id) {
  static const cv::Vec3b kColors[] = {{75, 25, 230},  {75, 180, 60},  {25, 225, 255},
                                      {200, 130, 0},  {48, 130, 245}, {180, 30, 145},
                                      {240, 240, 70}, {230, 50, 240}, {60, 245, 210}};
  return kColors[(id - 1) % 9];
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.5,
           cv::Scalar color = {20, 20, 20}) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

// Text with a white halo, readable on any colour; centred on `at`.
void tag(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar color) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 2, &base);
  const cv::Point o = at + cv::Point(-sz.width / 2, sz.height / 2);
  cv::putText(img, text, o, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, 4, cv::LINE_AA);
  cv::putText(img, text, o, cv::FONT_HERSHEY_SIMPLEX, scale, color, 2, cv::LINE_AA);
}

}  // namespace

void write_frame_pngs(const RgbdFrame& f, const std::string& prefix) {
  const int w = f.width, h = f.height;
  cv::Mat rgb(h, w, CV_8UC3), depth8(h, w, CV_8UC1), mask(h, w, CV_8UC3);
  float lo = 1e9f, hi = 0;
  for (Eigen::Index i = 0; i < f.depth.size(); ++i)
    if (f.depth.data()[i] > 0) {
      lo = std::min(lo, f.depth.data()[i]);
      hi = std::max(hi, f.depth.data()[i]);
    }
  if (hi <= lo) hi = lo + 1;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Index px = static_cast<Eigen::Index>(v) * w + u;
      rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(f.rgb(px, 2), f.rgb(px, 1), f.rgb(px, 0));
      const float z = f.depth(v, u);
      // Near is 255 (red in turbo), far is 0 (blue).
      depth8.at<std::uint8_t>(v, u) =
          z > 0 ? static_cast<std::uint8_t>(255.0f - 254.0f * (z - lo) / (hi - lo)) : 0;
      const int id = f.instance(v, u);
      mask.at<cv::Vec3b>(v, u) = id < 0    ? cv::Vec3b(0, 0, 0)
                                 : id == 0 ? cv::Vec3b(110, 110, 110)
                                           : palette(id);
    }
  cv::Mat depth;
  cv::applyColorMap(depth8, depth, cv::COLORMAP_TURBO);
  depth.setTo(cv::Scalar(0, 0, 0), depth8 == 0);
  char range[64];
  std::snprintf(range, sizeof range, "depth %.3f-%.3f m", lo, hi);
  label(depth, range, {6, 16}, 0.45, {255, 255, 255});
  save(prefix + "_rgb.png", rgb);
  save(prefix + "_depth.png", depth);
  save(prefix + "_mask.png", mask);
}

void write_top_down_png(const Problem& pr, const std::string& path, double ppm) {
  const SceneSpec& sc = pr.scene;
  const int margin = 40, title = 30;
  const int tw = static_cast<int>(sc.table.size_x * ppm),
            th = static_cast<int>(sc.table.size_y * ppm);
  const int panel_w = tw + 2 * margin, panel_h = th + 2 * margin + title;
  cv::Mat img(panel_h + 50, 2 * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));

  // Table frame (x right, y up) -> image pixel of panel `k`.
  auto px = [&](int k, double x, double y) {
    return cv::Point(static_cast<int>(k * panel_w + margin + tw / 2.0 + x * ppm),
                     static_cast<int>(title + margin + th / 2.0 - y * ppm));
  };
  // Footprint polygon: the convex hull of the rendering mesh seen from above.
  auto footprint = [&](int k, int obj, const PlanarPose& pose) {
    const TriangleMesh& m = sc.shapes[static_cast<std::size_t>(obj)].mesh;
    const Eigen::Isometry3d iso = pose.isometry();
    std::vector<cv::Point> pts, hull;
    for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) {
      const Eigen::Vector3d p = iso * m.vertices.row(i).transpose().cast<double>();
      pts.push_back(px(k, p.x(), p.y()));
    }
    cv::convexHull(pts, hull);
    return hull;
  };
  auto centre = [&](int k, const PlanarPose& p) { return px(k, p.x, p.y); };

  for (int k = 0; k < 2; ++k) {
    cv::rectangle(img, px(k, -sc.table.half_x(), sc.table.half_y()),
                  px(k, sc.table.half_x(), -sc.table.half_y()), cv::Scalar(200, 214, 226),
                  cv::FILLED);
    cv::rectangle(img, px(k, -sc.table.half_x(), sc.table.half_y()),
                  px(k, sc.table.half_x(), -sc.table.half_y()), cv::Scalar(90, 110, 130), 2);
    label(img, k == 0 ? "initial arrangement and the expert's moves" : "target arrangement",
          {k * panel_w + margin, title}, 0.6);
  }
  const cv::Scalar kGoal(40, 160, 40), kStorage(0, 140, 255);
  for (int o = 0; o < sc.size(); ++o) {
    const cv::Scalar c = bgr(sc.shapes[static_cast<std::size_t>(o)].color);
    for (int k = 0; k < 2; ++k) {
      const PlanarPose& at = (k == 0 ? sc.initial : sc.target)[static_cast<std::size_t>(o)];
      const std::vector<cv::Point> fp = footprint(k, o, at);
      cv::fillConvexPoly(img, fp, c, cv::LINE_AA);
      cv::polylines(img, fp, true, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    }
  }
  // Storage spots: where occupants were parked, outlined.
  for (const ExpertStep& st : pr.steps)
    if (!st.to_goal)
      cv::polylines(img, footprint(0, st.object, st.to), true, kStorage, 1, cv::LINE_AA);
  for (std::size_t s = 0; s < pr.steps.size(); ++s) {
    const ExpertStep& st = pr.steps[s];
    const cv::Point a = centre(0, st.from), b = centre(0, st.to);
    const cv::Scalar c = st.to_goal ? kGoal : kStorage;
    const double len = std::max(1.0, cv::norm(b - a));
    cv::arrowedLine(img, a, b, c, 2, cv::LINE_AA, 0, std::min(0.3, 14.0 / len));
  }
  // Step numbers a third of the way along each arrow (objects' centres are crowded).
  for (std::size_t s = 0; s < pr.steps.size(); ++s) {
    const ExpertStep& st = pr.steps[s];
    const cv::Point a = centre(0, st.from), b = centre(0, st.to);
    tag(img, std::to_string(s + 1), a + (b - a) * 0.35, 0.5, st.to_goal ? kGoal : kStorage);
  }
  for (int o = 0; o < sc.size(); ++o)
    for (int k = 0; k < 2; ++k)
      tag(img, std::to_string(o),
          centre(k, (k == 0 ? sc.initial : sc.target)[static_cast<std::size_t>(o)]), 0.55,
          {20, 20, 20});
  char legend[160];
  std::snprintf(legend, sizeof legend, "problem %lld: %d objects, %zu expert moves, expert %s",
                static_cast<long long>(pr.index), sc.size(), pr.steps.size(),
                pr.success ? "succeeded" : "FAILED");
  const int ly = panel_h + 20;
  label(img, legend, {margin, ly}, 0.5);
  cv::arrowedLine(img, {margin, ly + 18}, {margin + 40, ly + 18}, kGoal, 2, cv::LINE_AA);
  label(img, "goal move", {margin + 48, ly + 23}, 0.45);
  cv::arrowedLine(img, {margin + 150, ly + 18}, {margin + 190, ly + 18}, kStorage, 2, cv::LINE_AA);
  label(img, "storage move (outline: storage spot); arrow numbers: move order; black: object index",
        {margin + 198, ly + 23}, 0.45);
  save(path, img);
}

}  // namespace nerp::sim
