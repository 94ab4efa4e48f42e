#include "plan/plan_pictures.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "core/error.h"
#include "core/png.h"
#include "sim/problem_render.h"

namespace nerp::plan {
namespace {

const cv::Scalar kGoal(40, 160, 40), kStorage(0, 140, 255), kReject(40, 40, 220),
    kAccept(60, 180, 60), kInk(20, 20, 20), kInfeasible(130, 130, 130);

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

// The decision for node d.node at p: its proposals (circles accepted, red crosses rejected,
// grey squares out of the robot's reach or grasp), the cost map of its placement points, and the
// chosen move as an arrow.
void draw_decision(cv::Mat& img, const TopDown& td, const Decision& d, const Vec3& p) {
  for (Index b = 0; b < d.proposals.rows(); ++b) {
    const Vec3 q = p + d.proposals.row(b).transpose();
    const std::uint8_t why = static_cast<std::size_t>(b) < d.rejected.size()
                                 ? d.rejected[static_cast<std::size_t>(b)]
                                 : 0;
    if (why == 2)
      cv::rectangle(img, td.px(q) - cv::Point(3, 3), td.px(q) + cv::Point(3, 3), kInfeasible, 1,
                    cv::LINE_AA);
    else if (why)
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

// The key to the arrows at `key`: goal and storage move, then `more`.
void draw_move_key(cv::Mat& img, cv::Point key, const std::string& more) {
  cv::arrowedLine(img, key, key + cv::Point(36, 0), kGoal, 2, cv::LINE_AA);
  text(img, "goal move", key + cv::Point(44, 5), 0.45);
  cv::arrowedLine(img, key + cv::Point(140, 0), key + cv::Point(176, 0), kStorage, 2, cv::LINE_AA);
  text(img, "storage move; " + more, key + cv::Point(184, 5), 0.45);
}

// The caption lines and the key to the arrows, from row ly down.
void draw_caption(cv::Mat& img, const StepPicture& in, int ly) {
  const auto [line1, line2] = step_caption(in);
  text(img, line1, {10, ly}, 0.45);
  text(img, line2, {10, ly + 24}, 0.45);
  draw_move_key(img, {10, ly + 50}, "black outline: pose after the step; cost map bright = cheap");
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

namespace {

cv::Mat frame_image(const sim::RgbImage& rgb, const sim::CameraIntrinsics& cam) {
  cv::Mat img(cam.height, cam.width, CV_8UC3);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Index p = static_cast<Eigen::Index>(v) * cam.width + u;
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(rgb(p, 2), rgb(p, 1), rgb(p, 0));
    }
  return img;
}

// A table-frame point in a camera's image (camera_from_table, OpenCV axes); nullopt behind it.
std::optional<cv::Point> project(const Vec3& p, const Eigen::Isometry3d& camera_from_table,
                                 const sim::CameraIntrinsics& cam) {
  const Eigen::Vector3d c = camera_from_table * p.cast<double>();
  if (c.z() <= 1e-6) return std::nullopt;
  return cv::Point(static_cast<int>(std::lround(cam.fx * c.x() / c.z() + cam.cx)),
                   static_cast<int>(std::lround(cam.fy * c.y() / c.z() + cam.cy)));
}

// A colour per node, far apart in hue; grey for segments without a node.
cv::Scalar node_colour(int node) {
  if (node < 0) return cv::Scalar(150, 150, 150);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((node * 47) % 180, 200, 255)), out;
  cv::cvtColor(hsv, out, cv::COLOR_HSV2BGR);
  const cv::Vec3b v = out.at<cv::Vec3b>(0, 0);
  return cv::Scalar(v[0], v[1], v[2]);
}

// node_of (segments): the node of each segment, -1 none. Tints each segment's pixels in its
// node's colour (the same object the same colour in both frames); outlines segment `outline`.
void draw_segments(cv::Mat& img, const std::vector<graph::Segment>& segments,
                   const std::vector<int>& node_of, const Eigen::Isometry3d& camera_from_table,
                   const sim::CameraIntrinsics& cam, int outline, cv::Scalar outline_colour) {
  cv::Mat tint = img.clone();
  std::vector<cv::Point> hull;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    std::vector<cv::Point> px;
    for (Index r = 0; r < segments[k].points.rows(); ++r)
      if (const auto q = project(segments[k].points.row(r).transpose(), camera_from_table, cam))
        px.push_back(*q);
    for (const cv::Point& q : px) cv::circle(tint, q, 1, node_colour(node_of[k]), cv::FILLED);
    if (static_cast<int>(k) == outline && px.size() >= 3) cv::convexHull(px, hull);
  }
  cv::addWeighted(tint, 0.4, img, 0.6, 0, img);
  if (!hull.empty()) cv::polylines(img, hull, true, outline_colour, 2, cv::LINE_AA);
}

// (segments) the node of each current (or target) segment of a perception, -1 when unmatched.
std::vector<int> nodes_of_segments(const Perceived& per, std::size_t segments, bool target) {
  std::vector<int> out(segments, -1);
  const std::vector<int>& seg = target ? per.graph.target_segment : per.graph.current_segment;
  for (std::size_t i = 0; i < seg.size(); ++i)
    if (seg[i] >= 0 && static_cast<std::size_t>(seg[i]) < segments)
      out[static_cast<std::size_t>(seg[i])] = static_cast<int>(i);
  return out;
}

std::string frame_caption(const FrameAction& a) {
  const Decision& d = a.decision;
  char line[320];
  if (d.stop)
    std::snprintf(line, sizeof line, "decision %d: stop (%s); %d of %d moves left",
                  a.decision_index, d.reason.c_str(), a.horizon_left, a.horizon);
  else if (d.node < 0)
    std::snprintf(line, sizeof line, "decision %d: no action (%s)", a.decision_index,
                  d.reason.c_str());
  else
    std::snprintf(line, sizeof line,
                  "decision %d: node %d, %s move, delta (%+.3f, %+.3f, %+.3f) m (table frame), "
                  "goal score %.2f, %d of %d moves left, %.3f s",
                  a.decision_index, d.node, d.to_goal ? "goal" : "storage", d.delta.x(),
                  d.delta.y(), d.delta.z(), d.goal_score, a.horizon_left, a.horizon,
                  d.timing.total);
  return line;
}

}  // namespace

void write_frame_action_picture(const FrameAction& a, const FrameTarget& t,
                                const std::string& path) {
  const Decision& d = a.decision;
  const Perceived& per = a.perceived;
  const bool move = !d.stop && d.node >= 0 && d.node < per.num_nodes();
  const auto node = static_cast<std::size_t>(move ? d.node : 0);
  cv::Mat now = frame_image(a.rgb, a.camera);
  draw_segments(now, per.current_segments,
                nodes_of_segments(per, per.current_segments.size(), false), a.camera_from_table,
                a.camera, move ? per.graph.current_segment[node] : -1, kInk);
  const Eigen::Isometry3d target_camera = t.table_from_camera.inverse();
  cv::Mat target = frame_image(t.rgb, t.camera);
  draw_segments(target, t.perceived.segments,
                nodes_of_segments(per, t.perceived.segments.size(), true), target_camera, t.camera,
                move ? per.graph.target_segment[node] : -1, kInk);
  if (move) {
    const Vec3 p = per.graph.nodes.block<1, 3>(d.node, 0).transpose();
    for (Index m = 0; m < d.placement_points.rows(); ++m)
      if (const auto q =
              project(d.placement_points.row(m).transpose(), a.camera_from_table, a.camera))
        cv::circle(now, *q, 3, cv::Scalar(0, 220, 255), cv::FILLED, cv::LINE_AA);
    const auto from = project(p, a.camera_from_table, a.camera);
    const auto to = project(Vec3(p + d.delta), a.camera_from_table, a.camera);
    if (from && to) {
      const double len = std::max(1.0, cv::norm(*to - *from));
      cv::arrowedLine(now, *from, *to, d.to_goal ? kGoal : kStorage, 3, cv::LINE_AA, 0,
                      std::min(0.3, 14.0 / len));
    }
  }
  const int title = 26, gap = 10, foot = 56;
  const int width = now.cols + gap + target.cols;
  const int height = title + std::max(now.rows, target.rows) + foot;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  now.copyTo(img(cv::Rect(0, title, now.cols, now.rows)));
  target.copyTo(img(cv::Rect(now.cols + gap, title, target.cols, target.rows)));
  text(img, "current frame: segments tinted by node, chosen object (outline), move", {6, 18}, 0.5);
  text(img, "target frame: the same nodes' tints, the object's target (outline)",
       {now.cols + gap + 6, 18}, 0.5);
  const int ly = title + std::max(now.rows, target.rows) + 22;
  text(img, frame_caption(a), {6, ly}, 0.45);
  draw_move_key(img, {6, ly + 22}, "yellow dots: placement points (Algorithm 1 lines 34-38)");
  save(path, img);
}

}  // namespace nerp::plan
