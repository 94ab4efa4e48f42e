#include "plan/plan_pictures.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <utility>

#include "core/error.h"
#include "core/png.h"
#include "sim/problem_render.h"

namespace nerp::plan {
namespace {

const cv::Scalar kGoal(40, 160, 40), kStorage(0, 140, 255), kReject(40, 40, 220),
    kAccept(60, 180, 60), kInk(20, 20, 20);

void save(const std::string& path, const cv::Mat& img) {
  write_png(path, img.data, img.rows, img.cols, img.channels(), img.step);
}

cv::Scalar bgr(const Eigen::Vector3f& rgb) {
  return cv::Scalar(rgb.z() * 255.0, rgb.y() * 255.0, rgb.x() * 255.0);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5,
          cv::Scalar color = kInk) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

// Table frame (x right, y up) -> pixels of a top-down panel placed at `origin`.
struct TopDown {
  cv::Point origin;
  double ppm = 600;
  const sim::TableSpec* table = nullptr;
  cv::Point px(double x, double y) const {
    return origin + cv::Point(static_cast<int>((x + table->half_x()) * ppm),
                              static_cast<int>((table->half_y() - y) * ppm));
  }
  cv::Point px(const Vec3& p) const { return px(p.x(), p.y()); }
  cv::Size size() const {
    return {static_cast<int>(table->size_x * ppm), static_cast<int>(table->size_y * ppm)};
  }
  void draw_table(cv::Mat& img) const {
    const cv::Rect r(origin, size());
    cv::rectangle(img, r, cv::Scalar(200, 214, 226), cv::FILLED);
    cv::rectangle(img, r, cv::Scalar(90, 110, 130), 2);
  }
  // The convex hull of the shape's rendering mesh at `pose`, seen from above.
  std::vector<cv::Point> footprint(const sim::Shape& s, const Eigen::Isometry3d& pose) const {
    std::vector<cv::Point> pts, hull;
    for (Eigen::Index i = 0; i < s.mesh.vertices.rows(); ++i) {
      const Eigen::Vector3d p = pose * s.mesh.vertices.row(i).transpose().cast<double>();
      pts.push_back(px(p.x(), p.y()));
    }
    if (!pts.empty()) cv::convexHull(pts, hull);
    return hull;
  }
};

void cross(cv::Mat& img, cv::Point c, int r, cv::Scalar color, int thickness = 1) {
  cv::line(img, c + cv::Point(-r, -r), c + cv::Point(r, r), color, thickness, cv::LINE_AA);
  cv::line(img, c + cv::Point(-r, r), c + cv::Point(r, -r), color, thickness, cv::LINE_AA);
}

// The camera image of the scene with the objects at `poses`.
cv::Mat render_rgb(const sim::SceneSpec& scene, const std::vector<Eigen::Isometry3d>& poses,
                   const sim::CameraIntrinsics& camera, const Eigen::Isometry3d& camera_pose) {
  sim::World w = sim::build_world(scene, scene.initial);
  for (std::size_t k = 0; k < poses.size(); ++k) w.set_pose(static_cast<int>(k) + 1, poses[k]);
  const sim::RgbdFrame f = sim::RayCastCamera(camera, camera_pose).render(w);
  cv::Mat img(f.height, f.width, CV_8UC3);
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const Eigen::Index p = static_cast<Eigen::Index>(v) * f.width + u;
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(f.rgb(p, 2), f.rgb(p, 1), f.rgb(p, 0));
    }
  return img;
}

std::vector<Eigen::Isometry3d> target_poses(const sim::SceneSpec& scene) {
  std::vector<Eigen::Isometry3d> out;
  for (const sim::PlanarPose& p : scene.target) out.push_back(p.isometry());
  return out;
}

// Filled current footprints, outlined targets, object numbers.
void draw_objects(cv::Mat& img, const TopDown& td, const sim::SceneSpec& scene,
                  const std::vector<Eigen::Isometry3d>& now, bool outline_targets) {
  for (int k = 0; k < scene.size(); ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const sim::Shape& s = scene.shapes[kk];
    if (outline_targets)
      cv::polylines(img, td.footprint(s, scene.target[kk].isometry()), true, bgr(s.color), 2,
                    cv::LINE_AA);
    const std::vector<cv::Point> fp = td.footprint(s, now[kk]);
    cv::fillConvexPoly(img, fp, bgr(s.color), cv::LINE_AA);
    cv::polylines(img, fp, true, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  }
  for (int k = 0; k < scene.size(); ++k) {
    const Eigen::Vector3d c = now[static_cast<std::size_t>(k)].translation();
    text(img, std::to_string(k), td.px(c.x(), c.y()) + cv::Point(-4, 5), 0.45,
         cv::Scalar(255, 255, 255));
  }
}

// A camera at least 480 pixels wide with the episode's field of view.
sim::CameraIntrinsics picture_camera(const sim::CameraIntrinsics& c) {
  return c.width >= 480 ? c : sim::upscaled(c, (480 + c.width - 1) / c.width);
}

}  // namespace

std::vector<Eigen::Isometry3d> object_poses(const sim::World& world, int num_objects) {
  std::vector<Eigen::Isometry3d> out;
  for (int k = 0; k < num_objects; ++k) out.push_back(world.pose(k + 1));
  return out;
}

namespace {

// Each perceived node from above: a dot now, a cross at its target, a line between.
void draw_nodes(cv::Mat& img, const TopDown& td, const Perceived& per) {
  const Mat& nodes = per.graph.nodes;
  for (Index i = 0; i < nodes.rows(); ++i) {
    const Vec3 p = nodes.block<1, 3>(i, 0).transpose(), q = nodes.block<1, 3>(i, 3).transpose();
    cv::line(img, td.px(p), td.px(q), cv::Scalar(140, 140, 140), 1, cv::LINE_AA);
    cv::circle(img, td.px(p), 3, kInk, cv::FILLED, cv::LINE_AA);
    cross(img, td.px(q), 4, kInk);
  }
}

// The decision for node d.node at p: its proposals (circles accepted, crosses rejected), the
// cost map of its placement points, and the chosen move as an arrow.
void draw_decision(cv::Mat& img, const TopDown& td, const Decision& d, const Vec3& p) {
  for (Index b = 0; b < d.proposals.rows(); ++b) {
    const Vec3 q = p + d.proposals.row(b).transpose();
    if (static_cast<std::size_t>(b) < d.rejected.size() && d.rejected[static_cast<std::size_t>(b)])
      cross(img, td.px(q), 3, kReject);
    else
      cv::circle(img, td.px(q), 4, kAccept, 1, cv::LINE_AA);
  }
  // Cost map: bright (yellow) = cheap, dark (purple) = dear.
  const float max_cost = d.placement_cost.size() > 0 ? d.placement_cost.maxCoeff() : 0.0f;
  for (Index m = 0; m < d.placement_points.rows(); ++m) {
    const float c = max_cost > 0 ? d.placement_cost(m) / max_cost : 0.0f;
    cv::Mat one(1, 1, CV_8UC1, cv::Scalar(static_cast<int>(255 * (1 - c))));
    cv::Mat colour;
    cv::applyColorMap(one, colour, cv::COLORMAP_PLASMA);
    const cv::Vec3b v = colour.at<cv::Vec3b>(0, 0);
    cv::circle(img, td.px(Vec3(d.placement_points.row(m).transpose())), 3,
               cv::Scalar(v[0], v[1], v[2]), cv::FILLED, cv::LINE_AA);
  }
  const cv::Scalar c = d.to_goal ? kGoal : kStorage;
  const cv::Point a = td.px(p), b = td.px(Vec3(p + d.delta));
  const double len = std::max(1.0, cv::norm(b - a));
  cv::arrowedLine(img, a, b, c, 2, cv::LINE_AA, 0, std::min(0.3, 14.0 / len));
}

// The two caption lines under the map: what was decided, and what came of it.
std::pair<std::string, std::string> step_caption(const StepPicture& in) {
  const EpisodeStep& st = *in.step;
  const Decision& d = st.decision;
  char line1[256], line2[256];
  if (d.node >= 0 && d.fallback)
    std::snprintf(line1, sizeof line1,
                  "step %d: object %d (node %d), delta (%+.3f, %+.3f) m, storage move by the "
                  "fallback search (no rollout had a first step), planning %.3f s",
                  in.index, st.object, d.node, d.delta.x(), d.delta.y(), d.timing.total);
  else if (d.node >= 0)
    std::snprintf(line1, sizeof line1,
                  "step %d: object %d (node %d), delta (%+.3f, %+.3f) m, %s move, goal score "
                  "%.2f, planning %.3f s; best of %d rollouts ends at e = %.3f m after %d steps",
                  in.index, st.object, d.node, d.delta.x(), d.delta.y(),
                  d.to_goal ? "goal" : "storage", d.goal_score, d.timing.total, d.rollouts,
                  d.rollout_error, d.rollout_steps);
  else
    std::snprintf(line1, sizeof line1, "step %d: no action, planning %.3f s", in.index,
                  d.timing.total);
  std::snprintf(line2, sizeof line2, "%s; mean true error after the step %.4f m",
                st.execution.ok ? "executed" : ("FAILED: " + st.execution.failure).c_str(),
                st.true_error);
  return {line1, line2};
}

// The caption lines and the key to the arrows, from row ly down.
void draw_caption(cv::Mat& img, const StepPicture& in, int ly) {
  const auto [line1, line2] = step_caption(in);
  text(img, line1, {10, ly}, 0.45);
  text(img, line2, {10, ly + 24}, 0.45);
  const cv::Point key(10, ly + 50);
  cv::arrowedLine(img, key, key + cv::Point(36, 0), kGoal, 2, cv::LINE_AA);
  text(img, "goal move", key + cv::Point(44, 5), 0.45);
  cv::arrowedLine(img, key + cv::Point(140, 0), key + cv::Point(176, 0), kStorage, 2, cv::LINE_AA);
  text(img, "storage move; black outline: pose after the step; cost map bright = cheap",
       key + cv::Point(184, 5), 0.45);
}

}  // namespace

void write_step_picture(const StepPicture& in, const std::string& path) {
  NERP_CHECK(in.scene && in.step, "write_step_picture: scene and step are required");
  const sim::SceneSpec& scene = *in.scene;
  const EpisodeStep& st = *in.step;
  const Decision& d = st.decision;
  const sim::CameraIntrinsics cam = picture_camera(in.camera);
  const cv::Mat now_rgb = render_rgb(scene, in.before, cam, st.camera_pose);
  const cv::Mat target_rgb = render_rgb(scene, target_poses(scene), cam, st.camera_pose);

  const int title = 26, gap = 10;
  const int width = 2 * cam.width + gap;
  TopDown td;
  td.table = &scene.table;
  td.ppm = (width - 80) / scene.table.size_x;
  const int top_h = cam.height + title;
  td.origin = cv::Point(40, top_h + title + 20);
  const int height = td.origin.y + td.size().height + 20 + 80;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  now_rgb.copyTo(img(cv::Rect(0, title, cam.width, cam.height)));
  target_rgb.copyTo(img(cv::Rect(cam.width + gap, title, cam.width, cam.height)));
  text(img, "current view (before step " + std::to_string(in.index) + ")", {6, 18}, 0.55);
  text(img, "target view", {cam.width + gap + 6, 18}, 0.55);
  text(img,
       "from above: filled = now, outline = target; dot/cross = perceived node now/target; "
       "circles = accepted, x = rejected proposals",
       {6, top_h + title}, 0.42);

  td.draw_table(img);
  draw_objects(img, td, scene, in.before, true);
  if (in.perceived) draw_nodes(img, td, *in.perceived);
  if (in.perceived && d.node >= 0 && d.node < in.perceived->num_nodes())
    draw_decision(img, td, d, in.perceived->graph.nodes.block<1, 3>(d.node, 0).transpose());
  if (st.object >= 0 && st.execution.ok)
    cv::polylines(img,
                  td.footprint(scene.shapes[static_cast<std::size_t>(st.object)],
                               in.after[static_cast<std::size_t>(st.object)]),
                  true, kInk, 2, cv::LINE_AA);
  draw_caption(img, in, td.origin.y + td.size().height + 28);
  save(path, img);
}

void write_episode_picture(const sim::SceneSpec& scene,
                           const std::vector<Eigen::Isometry3d>& final_poses,
                           const EpisodeResult& result, const std::string& path) {
  const int title = 30, margin = 30;
  TopDown left, right;
  left.table = right.table = &scene.table;
  left.ppm = right.ppm = 700;
  const int panel_w = left.size().width + 2 * margin;
  left.origin = cv::Point(margin, title + margin);
  right.origin = cv::Point(panel_w + margin, title + margin);
  const int height = title + 2 * margin + left.size().height + 50;
  cv::Mat img(height, 2 * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<Eigen::Isometry3d> initial;
  for (const sim::PlanarPose& p : scene.initial) initial.push_back(p.isometry());

  left.draw_table(img);
  right.draw_table(img);
  draw_objects(img, left, scene, initial, false);
  draw_objects(img, right, scene, final_poses, true);
  text(img, "initial arrangement and the executed moves", {margin, 22}, 0.6);
  text(img, "final arrangement (outline: target)", {panel_w + margin, 22}, 0.6);
  // Moves drawn from the object's true position before each move.
  std::vector<Eigen::Vector3d> at;
  for (const auto& p : initial) at.push_back(p.translation());
  int number = 0;
  for (const EpisodeStep& st : result.steps) {
    if (st.object < 0 || !st.execution.ok) continue;
    ++number;
    Eigen::Vector3d& from = at[static_cast<std::size_t>(st.object)];
    const Eigen::Vector3d to =
        from + Eigen::Vector3d(st.decision.delta.x(), st.decision.delta.y(), 0);
    const cv::Point a = left.px(from.x(), from.y()), b = left.px(to.x(), to.y());
    const cv::Scalar c = st.decision.to_goal ? kGoal : kStorage;
    const double len = std::max(1.0, cv::norm(b - a));
    cv::arrowedLine(img, a, b, c, 2, cv::LINE_AA, 0, std::min(0.3, 14.0 / len));
    text(img, std::to_string(number), a + (b - a) * 0.4, 0.5, c);
    from = to;
  }
  char legend[256];
  std::snprintf(legend, sizeof legend,
                "%d actions (%d failed), %s; final mean error %.4f m, max %.4f m", result.actions,
                result.failed_executions, to_string(result.end_reason).c_str(), result.final_error,
                result.max_error);
  text(img, legend, {margin, height - 18}, 0.5);
  save(path, img);
}

}  // namespace nerp::plan
