#include "plan/frame_session.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/runtime.h"
#include "graph/cloud_file.h"
#include "graph/scene_graph.h"
#include "plan/model_bundle.h"
#include "plan/plan_log.h"
#include "sim/sha256.h"

namespace nerp::plan {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

json matrix16(const Eigen::Isometry3d& t) {  // row-major, as camera.json's T_base_camera
  json out = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.push_back(t.matrix()(r, c));
  return out;
}

// A position p (table frame) in every frame the action is reported in.
json position(const Vec3& p, const FrameAction& a) {
  const Eigen::Vector3d t = p.cast<double>();
  json j = {{"table", vec(t)}, {"camera", vec(a.camera_from_table * t)}};
  if (a.base_from_table) j["base"] = vec(*a.base_from_table * t);
  return j;
}

// A translation δ (table frame) in every frame.
json translation(const Vec3& d, const FrameAction& a) {
  const Eigen::Vector3d t = d.cast<double>();
  json j = {{"table", vec(t)}, {"camera", vec(a.camera_from_table.linear() * t)}};
  if (a.base_from_table) j["base"] = vec(a.base_from_table->linear() * t);
  return j;
}

json failed_move_json(const FailedMove& m) {
  return {{"from", vec(m.from.cast<double>())}, {"to", vec(m.to.cast<double>())}};
}

Vec3 vec3_at(const json& j, const std::string& what) {
  NERP_CHECK(j.is_array() && j.size() == 3, what + ": expected [x, y, z]");
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    NERP_CHECK(j[static_cast<std::size_t>(k)].is_number(), what + ": expected numbers");
    v(k) = j[static_cast<std::size_t>(k)].get<float>();
    NERP_CHECK(std::isfinite(v(k)), what + ": expected finite numbers");
  }
  return v;
}

FailedMove failed_move_at(const json& j, const std::string& what) {
  NERP_CHECK(j.is_object() && j.contains("from") && j.contains("to"),
             what + ": expected {\"from\": [x, y, z], \"to\": [x, y, z]}");
  return {vec3_at(j["from"], what + ".from"), vec3_at(j["to"], what + ".to")};
}

// The state's integer `key` (>= lo).
int int_at(const json& j, const char* key, int lo, const std::string& what) {
  NERP_CHECK(j.contains(key) && j[key].is_number_integer(),
             what + ": key '" + key + "': expected an integer");
  const auto v = j[key].get<std::int64_t>();
  NERP_CHECK(v >= lo && v <= 1000000,
             what + ": key '" + key + "': " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

}  // namespace

sim::CameraFrame read_frame(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path ply = fs::path(dir) / "cloud.ply", pcd = fs::path(dir) / "cloud.pcd";
  const bool has_ply = fs::exists(ply), has_pcd = fs::exists(pcd);
  if ((!has_ply && !has_pcd) || fs::exists(fs::path(dir) / "depth.png"))
    return sim::read_frame_folder(dir);
  NERP_CHECK(!(has_ply && has_pcd),
             dir + ": holds both cloud.ply and cloud.pcd (a frame has one cloud; remove one)");
  const fs::path cloud_path = has_ply ? ply : pcd;
  const std::string camera_file = (fs::path(dir) / "camera.json").string();
  NERP_CHECK(fs::is_regular_file(camera_file), camera_file + ": no such file (a " +
                                                   cloud_path.filename().string() +
                                                   " frame needs the camera's intrinsics)");
  json j = json::parse(read_file(camera_file), nullptr, false);
  NERP_CHECK(!j.is_discarded(), camera_file + ": not valid JSON");
  if (j.is_object() && !j.contains("depth_scale")) j["depth_scale"] = 0.001;  // unused here
  sim::CameraFrame f = sim::camera_of(j, camera_file);
  const graph::CloudFile c = has_ply ? graph::read_ply_cloud(cloud_path.string())
                                     : graph::read_pcd_cloud(cloud_path.string());
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  f.depth = MatT<float>::Zero(h, w);
  f.rgb = sim::RgbImage::Constant(static_cast<Index>(w) * h, 3, 0);
  Index placed = 0;
  for (Index i = 0; i < c.points.rows(); ++i) {
    const float x = c.points(i, 0), y = c.points(i, 1), z = c.points(i, 2);
    if (!(z > 0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    const auto u = static_cast<long>(std::lround(f.intrinsics.fx * x / z + f.intrinsics.cx));
    const auto v = static_cast<long>(std::lround(f.intrinsics.fy * y / z + f.intrinsics.cy));
    if (u < 0 || v < 0 || u >= w || v >= h) continue;
    float& d = f.depth(v, u);
    if (d > 0 && d <= z) continue;  // a nearer point owns the pixel
    placed += d == 0;
    d = z;
    f.rgb.row(v * w + u) = c.rgb.row(i);
  }
  NERP_CHECK(placed > 0, cloud_path.string() + ": none of its " + std::to_string(c.points.rows()) +
                             " points lies in front of the camera and inside the " +
                             std::to_string(w) + " x " + std::to_string(h) + " image of " +
                             camera_file + " (is the cloud in the camera frame, in metres?)");
  return f;
}

graph::ObservedCloud frame_cloud(const sim::CameraFrame& frame) {
  sim::RgbdFrame rgbd = frame.to_rgbd();
  rgbd.camera_pose = Eigen::Isometry3d::Identity();  // the camera's own frame
  const sim::PointCloud pc = sim::frame_to_cloud(rgbd, /*include_table=*/true);
  graph::ObservedCloud out;
  out.points = pc.points;
  out.rgb = pc.rgb.cast<float>() / 255.0f;
  return out;
}

sim::CameraFrame decimated(const sim::CameraFrame& f, int stride) {
  NERP_CHECK(stride >= 1, "decimated: stride must be >= 1, got " + std::to_string(stride));
  if (stride == 1) return f;
  sim::CameraFrame out = f;
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  const int ws = (w + stride - 1) / stride, hs = (h + stride - 1) / stride;
  out.intrinsics.width = ws;
  out.intrinsics.height = hs;
  out.intrinsics.fx = f.intrinsics.fx / stride;
  out.intrinsics.fy = f.intrinsics.fy / stride;
  out.intrinsics.cx = f.intrinsics.cx / stride;
  out.intrinsics.cy = f.intrinsics.cy / stride;
  out.depth.resize(hs, ws);
  out.rgb.resize(static_cast<Index>(hs) * ws, 3);
  for (int v = 0; v < hs; ++v)
    for (int u = 0; u < ws; ++u) {
      out.depth(v, u) = f.depth(v * stride, u * stride);
      out.rgb.row(static_cast<Index>(v) * ws + u) =
          f.rgb.row(static_cast<Index>(v) * stride * w + static_cast<Index>(u) * stride);
    }
  return out;
}

LastExecution parse_last_execution(const std::string& name, const std::string& what) {
  if (name == "none") return LastExecution::kNone;
  if (name == "ok") return LastExecution::kOk;
  if (name == "failed") return LastExecution::kFailed;
  throw Error(what + ": '" + name + "': expected ok, failed or none");
}

json SessionState::to_json() const {
  json j;
  j["format"] = "nerp-session-state/1";
  j["seed"] = seed;
  j["decisions"] = decisions;
  j["horizon"] = horizon;
  j["horizon_left"] = horizon_left;
  j["actions"] = actions;
  j["failed_in_row"] = failed_in_row;
  j["pending"] = pending ? failed_move_json(*pending) : json();
  j["failed_moves"] = json::array();
  for (const FailedMove& m : failed_moves) j["failed_moves"].push_back(failed_move_json(m));
  if (!target.empty()) j["target"] = target;
  if (table)
    j["table"] = {{"size_x", table->spec.size_x},
                  {"size_y", table->spec.size_y},
                  {"inliers", table->inliers},
                  {"T_camera_table", matrix16(table->frame_from_table)}};
  return j;
}

SessionState SessionState::from_json(const json& j, const std::string& what) {
  NERP_CHECK(j.is_object() && j.value("format", std::string()) == "nerp-session-state/1",
             what + ": not a nerp session state (expected \"format\": \"nerp-session-state/1\")");
  SessionState s;
  NERP_CHECK(j.contains("seed") && j["seed"].is_number_unsigned(),
             what + ": key 'seed': expected an unsigned integer");
  s.seed = j["seed"].get<std::uint64_t>();
  s.decisions = int_at(j, "decisions", 0, what);
  s.horizon = int_at(j, "horizon", -1, what);
  s.horizon_left = int_at(j, "horizon_left", -1000000, what);
  s.actions = int_at(j, "actions", 0, what);
  s.failed_in_row = int_at(j, "failed_in_row", 0, what);
  if (j.contains("pending") && !j["pending"].is_null())
    s.pending = failed_move_at(j["pending"], what + ": pending");
  NERP_CHECK(j.contains("failed_moves") && j["failed_moves"].is_array(),
             what + ": key 'failed_moves': expected a list");
  for (std::size_t k = 0; k < j["failed_moves"].size(); ++k)
    s.failed_moves.push_back(
        failed_move_at(j["failed_moves"][k], what + ": failed_moves[" + std::to_string(k) + "]"));
  if (j.contains("target")) {
    NERP_CHECK(j["target"].is_string(), what + ": key 'target': expected the target's digest");
    s.target = j["target"].get<std::string>();
  }
  if (j.contains("table")) {
    const json& t = j["table"];
    const std::string tw = what + ": table";
    NERP_CHECK(t.is_object() && t.contains("size_x") && t["size_x"].is_number() &&
                   t.contains("size_y") && t["size_y"].is_number() && t.contains("T_camera_table"),
               tw + ": expected size_x, size_y and T_camera_table (16 numbers)");
    PerceivedTable table;
    table.spec.size_x = t["size_x"].get<double>();
    table.spec.size_y = t["size_y"].get<double>();
    table.inliers = t.value("inliers", 0);
    table.spec.validate();
    table.frame_from_table = sim::rigid_from_json(t["T_camera_table"], tw + ".T_camera_table");
    s.table = table;
  }
  return s;
}

FramePlanner::FramePlanner(const std::string& model, const std::string& collision,
                           PlanSettings settings)
    : settings_(std::move(settings)) {
  const PerceptionParams& per = settings_.episode.perception;
  NERP_CHECK(!needs_instance_ids(per),
             "planning from camera frames: episode.perception.segmentation.method and "
             "episode.perception.alignment must not be oracle (frames carry no instance ids); "
             "use pcl and features");
  const bool use_net = settings_.planner.collision == CollisionMode::kNet;
  NERP_CHECK(!use_net || !collision.empty(),
             "--collision RUN is required (a collision-net folder), or planner.collision=none");
  configure_runtime(settings_.planner.threads);
  models_ = ModelBundle::load(model, use_net ? collision : "", settings_.planner.collision_points);
  planner_ = std::make_unique<NerpPlanner>(settings_.planner, models_->planner_model(),
                                           models_->collision_model());
  hashes_["core"] = model_folder_hash(model);
  if (use_net) hashes_["collision"] = model_folder_hash(collision);
}

FramePlanner::~FramePlanner() = default;

int FramePlanner::stride_for(const sim::CameraFrame& frame) const {
  const double planning_width =
      settings_.episode.view.camera.width * settings_.episode.view.render_scale;
  return std::max(1, static_cast<int>(std::lround(frame.intrinsics.width / planning_width)));
}

FrameTarget FramePlanner::perceive_target(const sim::CameraFrame& full, const std::string& what,
                                          const std::optional<PerceivedTable>& table) const {
  const sim::CameraFrame target = decimated(full, stride_for(full));
  const graph::ObservedCloud cloud = frame_cloud(target);
  FrameTarget t;
  if (table) {
    t.table = *table;
  } else {
    std::optional<Eigen::Matrix3d> base;  // the base's axes seen from the camera
    if (target.base_from_camera) base = target.base_from_camera->linear();
    t.table = perceive_table(cloud, base, settings_.episode.perception, what);
  }
  const auto perceive_in_table = [&] {
    t.table_from_camera = t.table.frame_from_table.inverse();
    const ViewGeometry view{target.intrinsics, t.table_from_camera};
    t.perceived = plan::perceive_target(graph::transformed(cloud, t.table_from_camera),
                                        settings_.episode.perception, &view);
  };
  perceive_in_table();
  // A table given (from a state file) was covered when it was first perceived.
  if (!table && cover_resting_objects(t.table, t.perceived.segments, settings_.episode.perception))
    perceive_in_table();
  if (target.base_from_camera)
    t.base_from_table = *target.base_from_camera * t.table.frame_from_table;
  t.camera = full.intrinsics;  // pictures are drawn at the frame's own resolution
  t.rgb = full.rgb;
  sim::Sha256 h;
  const sim::CameraIntrinsics& k = full.intrinsics;
  const double intrinsics[] = {double(k.width), double(k.height), k.fx, k.fy, k.cx, k.cy};
  h.update(intrinsics, sizeof intrinsics);
  if (full.base_from_camera) h.update(full.base_from_camera->data(), 16 * sizeof(double));
  h.update(full.depth.data(), sizeof(float) * static_cast<std::size_t>(full.depth.size()));
  h.update(full.rgb.data(), static_cast<std::size_t>(full.rgb.size()));
  t.digest = h.hex_digest();
  return t;
}

FrameAction FramePlanner::decide(const FrameTarget& target, const sim::CameraFrame& current,
                                 const std::string& what, SessionState& state, LastExecution last) {
  NERP_CHECK(state.target.empty() || state.target == target.digest,
             what +
                 ": the session state was made for another target frame (a state belongs to "
                 "one rearrangement: start a new state file for a new target)");
  state.target = target.digest;
  // The last action's result (Algorithm 1 line 33; a failure gives the horizon back).
  if (state.pending) {
    NERP_CHECK(last != LastExecution::kNone,
               what + ": decision " + std::to_string(state.decisions - 1) +
                   " handed out an action that has no report; say how it went (last execution "
                   "ok or failed)");
    if (last == LastExecution::kOk) {
      state.horizon_left -= 1;
      state.failed_in_row = 0;
      forget_failed_moves(state.failed_moves, state.pending->from, settings_.episode.failed_moves);
    } else {
      state.failed_moves.push_back(*state.pending);
      state.failed_in_row += 1;
    }
    state.actions += 1;
    state.pending.reset();
  } else {
    NERP_CHECK(last == LastExecution::kNone,
               what +
                   ": a last execution was reported, but no action is pending (the session "
                   "is new, or its last decision was a stop or found no action)");
  }

  // The current frame in the table frame.
  NERP_CHECK(target.base_from_table.has_value() == current.base_from_camera.has_value(),
             what + ": the target frame " +
                 (target.base_from_table ? "has T_base_camera and the current frame has not"
                                         : "has no T_base_camera and the current frame has") +
                 "; give it in both (a moving camera) or in neither (a fixed camera)");
  FrameAction a;
  a.top_band = settings_.episode.perception.node_position.top_band;
  a.camera = current.intrinsics;
  a.rgb = current.rgb;
  const sim::CameraFrame seen = decimated(current, stride_for(current));
  const Eigen::Isometry3d table_from_camera =
      target.base_from_table ? target.base_from_table->inverse() * *current.base_from_camera
                             : target.table_from_camera;
  a.camera_from_table = table_from_camera.inverse();
  if (target.base_from_table) a.base_from_table = target.base_from_table;
  const auto t0 = Clock::now();
  const ViewGeometry view{seen.intrinsics, table_from_camera};
  a.perceived = perceive(graph::transformed(frame_cloud(seen), table_from_camera), target.perceived,
                         settings_.episode.perception, &view);
  const double perception_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // The budget, from the first view (Algorithm 1 lines 2-3).
  if (state.horizon < 0) {
    const auto k = static_cast<int>(a.perceived.current_segments.size());
    state.horizon = settings_.episode.horizon == HorizonMode::kTwiceObjects ? 2 * k : k + 1;
    state.horizon_left = state.horizon;
  }
  a.horizon = state.horizon;
  a.horizon_left = state.horizon_left;
  a.decision_index = state.decisions;
  state.decisions += 1;

  auto stop = [&](const std::string& why) {
    a.decision.stop = true;
    a.decision.reason = why;
    a.decision.timing.perception = a.decision.timing.total = perception_s;
    return a;
  };
  if (a.perceived.num_nodes() == 0)
    return stop("no object perceived that matches one in the target frame");
  if (state.horizon_left <= 0) return stop("out of budget");
  if (state.failed_in_row >= settings_.episode.max_failed_executions)
    return stop(std::to_string(state.failed_in_row) + " failed executions in a row");

  DecisionContext ctx;
  ctx.perceived = &a.perceived;
  ctx.table = &target.table.spec;
  ctx.horizon_left = state.horizon_left;
  ctx.step = state.actions;
  ctx.failed_moves = &state.failed_moves;
  Rng rng = Rng(state.seed).split(static_cast<std::uint64_t>(a.decision_index));
  a.decision = planner_->decide(ctx, rng);
  a.decision.timing.perception = perception_s;
  a.decision.timing.total += perception_s;
  if (!a.decision.stop && a.decision.node >= 0) {
    const Vec3 from = a.perceived.graph.nodes.block<1, 3>(a.decision.node, 0).transpose();
    state.pending = FailedMove{from, from + a.decision.delta};
  } else if (!a.decision.stop) {
    state.failed_in_row += 1;  // no action found: a failed step that costs no budget
  }
  return a;
}

json action_to_json(const FrameAction& a, const FrameTarget& target, const json& model_hashes) {
  const Decision& d = a.decision;
  json j;
  j["nerp_version"] = version_string();
  j["models"] = model_hashes;
  j["decision"] = a.decision_index;
  j["status"] = d.stop ? "stop" : d.node < 0 ? "no_action" : "move";
  j["reason"] = d.reason;
  j["horizon"] = a.horizon;
  j["horizon_left"] = a.horizon_left;
  j["table"] = {{"size_x", target.table.spec.size_x},
                {"size_y", target.table.spec.size_y},
                {"T_camera_table", matrix16(a.camera_from_table)}};
  if (a.base_from_table) j["table"]["T_base_table"] = matrix16(*a.base_from_table);

  const Perceived& per = a.perceived;
  json nodes = json::array();
  for (int i = 0; i < per.num_nodes(); ++i) {
    const Vec3 p_t = per.graph.nodes.block<1, 3>(i, 0).transpose();
    const Vec3 p_T = per.graph.nodes.block<1, 3>(i, 3).transpose();
    nodes.push_back({{"node", i},
                     {"segment", per.graph.current_segment[static_cast<std::size_t>(i)]},
                     {"target_segment", per.graph.target_segment[static_cast<std::size_t>(i)]},
                     {"p_t", position(p_t, a)},
                     {"p_T", position(p_T, a)},
                     {"error", graph::planar_offset(per.graph.nodes, i)}});
  }
  j["nodes"] = nodes;
  j["segments"] = {{"current", per.current_segments.size()},
                   {"target", per.target_segments.size()},
                   {"unmatched_current", per.alignment.unmatched_current},
                   {"unmatched_target", per.alignment.unmatched_target}};

  if (!d.stop && d.node >= 0) {
    const auto seg =
        static_cast<std::size_t>(per.graph.current_segment[static_cast<std::size_t>(d.node)]);
    const graph::Segment& s = per.current_segments[seg];
    const Vec3 p_t = per.graph.nodes.block<1, 3>(d.node, 0).transpose();
    json points = json::array();  // camera frame
    const Mat cam = graph::transformed_points(s.points, a.camera_from_table);
    for (Index r = 0; r < cam.rows(); ++r) points.push_back({cam(r, 0), cam(r, 1), cam(r, 2)});
    j["object"] = {{"node", d.node},
                   {"segment", seg},
                   {"points", s.size()},
                   {"points_camera", points},
                   {"position", position(p_t, a)},
                   {"centroid", position(s.centroid(), a)},
                   {"top", position(s.top_centroid(a.top_band), a)}};
    j["move"] = d.to_goal ? "goal" : "storage";
    j["storage_fallback"] = d.fallback;
    j["goal_score"] = d.goal_score;
    j["delta"] = translation(d.delta, a);
    j["destination"] = position(p_t + d.delta, a);
    json placements = json::array();
    for (Index m = 0; m < d.placement_points.rows(); ++m) {
      json p = position(d.placement_points.row(m).transpose(), a);
      p["rank"] = m;
      p["cost"] = d.placement_cost(m);
      placements.push_back(p);
    }
    j["placements"] = placements;
    json plan = json::array();
    for (const Decision::ImaginedStep& st : d.imagined)
      plan.push_back({{"node", st.node},
                      {"delta", translation(st.delta, a)},
                      {"goal_score", st.goal_score},
                      {"error_after", st.error}});
    j["imagined_plan"] = plan;
    j["rollout_error"] = d.rollout_error;
  }
  j["timing_s"] = timing_to_json(d.timing);
  return j;
}

}  // namespace nerp::plan
