#include "plan/plan_log.h"

#include "core/atomic_file.h"
#include "core/log.h"

namespace nerp::plan {
namespace {

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
nlohmann::json rows(const Mat& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    out.push_back(row);
  }
  return out;
}
nlohmann::json list(const RowVec& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}
nlohmann::json pose(const sim::PlanarPose& p) {
  return {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}};
}

}  // namespace

nlohmann::json decision_to_json(const Decision& d) {
  nlohmann::json j;
  j["stop"] = d.stop;
  j["node"] = d.node;
  j["object"] = d.object;
  j["delta"] = vec(d.delta);
  j["to_goal"] = d.to_goal;
  j["goal_score"] = d.goal_score;
  j["reason"] = d.reason;
  j["fallback"] = d.fallback;
  j["rollouts"] = d.rollouts;
  j["rollout_steps"] = d.rollout_steps;
  j["rollout_error"] = d.rollout_error;
  j["imagined"] = nlohmann::json::array();  // the rest of the chosen rollout
  for (const Decision::ImaginedStep& st : d.imagined)
    j["imagined"].push_back({{"node", st.node},
                             {"delta", vec(st.delta)},
                             {"goal_score", st.goal_score},
                             {"error_after", st.error}});
  j["proposals"] = rows(d.proposals);
  j["rejected"] = d.rejected;  // 0 accepted, 1 rejected, 2 beyond the robot (robot_aware)
  j["ungraspable"] = d.ungraspable;
  j["proposal_scores"] = list(d.proposal_scores);
  j["placement_points"] = rows(d.placement_points);
  j["placement_cost"] = list(d.placement_cost);
  j["timing_s"] = timing_to_json(d.timing);
  return j;
}

nlohmann::json timing_to_json(const DecisionTiming& t) {
  return {{"perception", t.perception}, {"encoder", t.encoder}, {"proposals", t.proposals},
          {"collision", t.collision},   {"goal", t.goal},       {"total", t.total}};
}

nlohmann::json episode_to_json(const EpisodeResult& r, const std::vector<double>& thresholds) {
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t s = 0; s < r.steps.size(); ++s) {
    const EpisodeStep& st = r.steps[s];
    nlohmann::json j = decision_to_json(st.decision);
    j["step"] = s;
    j["object"] = st.object;
    j["horizon_left"] = st.horizon_left;
    j["executed"] = st.execution.ok;
    j["failure"] = st.execution.failure;
    j["failure_mode"] = to_string(st.execution.mode);
    j["true_error_m"] = st.true_error;
    steps.push_back(j);
  }
  nlohmann::json success = nlohmann::json::object();
  for (std::size_t k = 0; k < thresholds.size() && k < r.success.size(); ++k)
    success[std::to_string(thresholds[k])] = r.success[k] != 0;
  // The table the planner planned on: estimated (its frame in the world's) or the simulator's.
  nlohmann::json table = {{"source", r.table.inliers > 0 ? "estimated" : "true"},
                          {"size_m", {r.table.spec.size_x, r.table.spec.size_y}}};
  if (r.table.inliers > 0) {
    nlohmann::json m = nlohmann::json::array();
    for (int i = 0; i < 4; ++i)
      m.push_back({r.table.frame_from_table(i, 0), r.table.frame_from_table(i, 1),
                   r.table.frame_from_table(i, 2), r.table.frame_from_table(i, 3)});
    table["world_from_table"] = m;
    table["inliers"] = r.table.inliers;
    table["extent_error_m"] = r.table_extent_error;
  }
  return {{"steps", steps},
          {"table", table},
          {"result",
           {{"success", success},
            {"thresholds_m", thresholds},
            {"actions", r.actions},
            {"failed_executions", r.failed_executions},
            {"failure_modes", failure_mode_names(r.failure_modes)},
            {"stopped_by_policy", r.stopped_by_policy},
            {"out_of_budget", r.out_of_budget},
            {"end_reason", to_string(r.end_reason)},
            {"horizon", r.horizon},
            {"final_error_m", r.final_error},
            {"max_error_m", r.max_error},
            {"decision_seconds", r.decision_seconds}}}};
}

nlohmann::json scene_to_json(const sim::SceneSpec& scene) {
  nlohmann::json objects = nlohmann::json::array();
  for (int k = 0; k < scene.size(); ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const sim::Shape& s = scene.shapes[kk];
    objects.push_back({{"family", std::string(sim::family_name(s.family))},
                       {"params", s.params},
                       {"color", {s.color.x(), s.color.y(), s.color.z()}},
                       {"initial", pose(scene.initial[kk])},
                       {"target", pose(scene.target[kk])}});
  }
  return {{"table",
           {{"size_x", scene.table.size_x},
            {"size_y", scene.table.size_y},
            {"thickness", scene.table.thickness}}},
          {"objects", objects}};
}

namespace {
// Per node: the translation before and after the view registration, its cost there and the
// points that voted (an empty array when the registration is off).
nlohmann::json registration_to_json(const std::vector<Registration>& regs) {
  nlohmann::json out = nlohmann::json::array();
  for (const Registration& r : regs)
    out.push_back({{"delta0", {r.delta0.x(), r.delta0.y(), r.delta0.z()}},
                   {"delta", {r.delta.x(), r.delta.y(), r.delta.z()}},
                   {"cost0", r.cost0},
                   {"cost", r.cost},
                   {"votes", r.votes},
                   {"refined", r.refined}});
  return out;
}
}  // namespace

nlohmann::json perception_to_json(const Perceived& p) {
  nlohmann::json sizes = nlohmann::json::array(), target_sizes = nlohmann::json::array();
  for (const auto& s : p.current_segments) sizes.push_back(s.size());
  for (const auto& s : p.target_segments) target_sizes.push_back(s.size());
  return {{"current_segment_points", sizes},
          {"target_segment_points", target_sizes},
          {"nodes", rows(p.graph.nodes)},
          {"node_object", p.node_object},
          {"node_current_segment", p.graph.current_segment},
          {"unmatched_current", p.alignment.unmatched_current},
          {"unmatched_target", p.alignment.unmatched_target},
          {"observed_error_m", p.error()},
          {"registration", registration_to_json(p.registration)}};
}

void write_plan_log(const std::string& path, const PlanLogInfo& info, const sim::SceneSpec& scene,
                    const EpisodeResult& result, const std::vector<double>& thresholds) {
  nlohmann::json j = episode_to_json(result, thresholds);
  for (std::size_t s = 0; s < info.perception.size() && s < j["steps"].size(); ++s)
    j["steps"][s]["perception"] = info.perception[s];
  j["nerp_version"] = version_string();
  j["seed"] = info.seed;
  j["planner"] = info.planner;
  j["executor"] = info.executor;
  j["model"] = info.model_dir;
  j["collision_model"] = info.collision_dir;
  j["source"] = info.source;
  j["problem"] = info.problem;
  j["config"] = info.config_yaml;
  const sim::CameraIntrinsics& c = info.camera;
  nlohmann::json pose = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) pose.push_back(info.camera_pose.matrix()(r, k));
  j["camera"] = {{"width", c.width}, {"height", c.height}, {"fx", c.fx},      {"fy", c.fy},
                 {"cx", c.cx},       {"cy", c.cy},         {"pose_4x4", pose}};
  j["scene"] = scene_to_json(scene);
  atomic_write(path, j.dump(2) + "\n");
}

}  // namespace nerp::plan
