// nerp plan: run the NeRP planner (Algorithm 1) on one problem, executing every decision with
// the teleport or the Panda executor, and write what it did (per-step pictures, a JSON log; with
// the Panda, frame sequences of the arm and a video).
#include <cstdio>
#include <string>
#include <vector>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/log.h"
#include "core/stats.h"
#include "plan/frame_session.h"
#include "plan/plan_pictures.h"
#include "plan/plan_run.h"
#include "plan/plan_settings.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

const char* kSceneHelp =
    "Scene file (YAML) instead of --data:\n"
    "  table: {size_x: 0.8, size_y: 0.6, thickness: 0.04}\n"
    "  camera: {distance: 0.9, elevation_deg: 60, azimuth_deg: -90}   # optional; else random\n"
    "  objects:            # numbered from 0; poses [x, y, yaw_deg] on the table (centre origin)\n"
    "    0: {family: box, params: [0.07, 0.06, 0.08], color: [0.85, 0.15, 0.1],\n"
    "        initial: [-0.1, 0.0, 0], target: [0.1, 0.0, 0]}\n"
    "    1: {family: cylinder, params: [0.035, 0.1], initial: [0.1, 0.0, 0], "
    "target: [-0.1, 0.0, 0]}\n"
    "  Families and their params (metres): box [size_x, size_y, size_z], cylinder [radius, "
    "height], ellipsoid [semi_x, semi_y, semi_z], cone [radius, height], bowl [radius, height, "
    "thickness, foot_radius], mug [radius, height, wall, handle_radius, handle_thickness], "
    "bottle [body_radius, body_height, shoulder_height, neck_radius, neck_height]. Objects must "
    "not overlap and must stand on the table, initially and at their targets.";

struct Args {
  std::string model, collision, data, scene, out, config, executor;
  std::string current, target, state, last_execution = "none";
  long long problem = 0;
  long long seed = -1;
  bool force = false, no_pictures = false, quiet = false;
  std::vector<std::string> overrides;
};

void print_result(const plan::PlanRunResult& run, const std::vector<double>& thresholds,
                  const std::string& out) {
  const plan::EpisodeResult& r = run.episode;
  const double median_s = r.decision_seconds.empty() ? 0 : median(r.decision_seconds);
  std::string success;
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%.0f mm: %s", k ? ", " : "", 1000 * thresholds[k],
                  r.success[k] ? "yes" : "no");
    success += buf;
  }
  std::string modes;
  for (const auto& [mode, n] : r.failure_modes)
    modes += (modes.empty() ? " (" : ", ") + plan::to_string(mode) + " " + std::to_string(n);
  if (!modes.empty()) modes += ")";
  std::printf(
      "result: %s after %d actions (%d failed%s, horizon %d); success %s; final error mean %.4f m, "
      "max %.4f m; median planning time %.3f s per decision -> %s\n",
      plan::to_string(r.end_reason).c_str(), r.actions, r.failed_executions, modes.c_str(),
      r.horizon, success.c_str(), r.final_error, r.max_error, median_s, out.c_str());
  if (run.used_panda) {
    const plan::PandaStats& ps = run.panda;
    std::printf(
        "panda: %lld control steps (+%lld interpolated), %.3f s in MPPI (%.1f ms per step), "
        "%lld net pairs, %lld guarded releases\n",
        static_cast<long long>(ps.control_steps), static_cast<long long>(ps.line_steps),
        ps.mppi_seconds,
        ps.control_steps ? 1000 * ps.mppi_seconds / static_cast<double>(ps.control_steps) : 0.0,
        static_cast<long long>(ps.net_pairs), static_cast<long long>(ps.guarded_releases));
  }
}

void run_plan(const Args& a) {
  Config resolved;
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  if (!a.executor.empty()) ov.push_back("executor=" + a.executor);
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov, &resolved);
  plan::PlanRunOptions o;
  o.model = a.model;
  o.collision = a.collision;
  o.data = a.data;
  o.problem = a.problem;
  o.scene = a.scene;
  o.out = a.out;
  o.force = a.force;
  o.pictures = !a.no_pictures;
  const plan::PlanRunResult r = plan::run_plan(o, st, resolved);
  print_result(r, st.episode.thresholds, a.out);
}

// One decision from two camera frames (docs/design.md §15): action.json (+ action.png) in
// --out, the session carried in --state.
void run_frame_plan(const Args& a) {
  namespace fs = std::filesystem;
  NERP_CHECK(!a.target.empty(),
             "--current needs --target FRAME (a frame folder of how the table should look)");
  NERP_CHECK(a.data.empty() && a.scene.empty(),
             "--current/--target plan from camera frames; --data and --scene are for simulated "
             "problems: give one or the other");
  NERP_CHECK(a.executor.empty(),
             "--executor: planning from frames hands the action to your robot; there is no "
             "executor to choose");
  const plan::LastExecution last = plan::parse_last_execution(a.last_execution, "--last-execution");
  if (fs::exists(a.out)) {
    NERP_CHECK(fs::is_directory(a.out), "--out " + a.out + ": exists and is not a folder");
    NERP_CHECK(a.force || !fs::exists(fs::path(a.out) / "action.json"),
               "--out " + a.out +
                   ": holds an action.json already; choose another folder (one per step), or "
                   "pass --force to replace it");
  }
  Config resolved;
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov, &resolved);
  plan::SessionState state;
  state.seed = st.seed;
  if (!a.state.empty() && fs::exists(a.state)) {
    const nlohmann::json j = nlohmann::json::parse(read_file(a.state), nullptr, false);
    NERP_CHECK(!j.is_discarded(), a.state +
                                      ": not JSON (a session state written by nerp plan "
                                      "--state)");
    state = plan::SessionState::from_json(j, a.state);
  }
  const sim::CameraFrame target_frame = plan::read_frame(a.target);
  const sim::CameraFrame current_frame = plan::read_frame(a.current);
  plan::FramePlanner planner(a.model, a.collision, st);
  const plan::FrameTarget target = planner.perceive_target(target_frame, a.target, state.table);
  if (!state.table) state.table = target.table;
  const plan::FrameAction action = planner.decide(target, current_frame, a.current, state, last);

  fs::create_directories(a.out);
  nlohmann::json j = plan::action_to_json(action, target, planner.model_hashes());
  j["seed"] = state.seed;
  j["frames"] = {{"current", a.current}, {"target", a.target}};
  atomic_write((fs::path(a.out) / "action.json").string(), j.dump(2) + "\n");
  if (!a.no_pictures)
    plan::write_frame_action_picture(action, target, (fs::path(a.out) / "action.png").string());
  if (!a.state.empty()) atomic_write(a.state, state.to_json().dump(2) + "\n");
  const plan::Decision& d = action.decision;
  if (d.stop || d.node < 0) {
    std::printf("decision %d: %s (%s) -> %s/action.json\n", action.decision_index,
                d.stop ? "stop" : "no action", d.reason.c_str(), a.out.c_str());
    return;
  }
  const std::string frame = action.base_from_table ? "base" : "camera";
  const nlohmann::json& delta = j["delta"][frame];
  std::printf(
      "decision %d: move node %d (%s move, goal score %.2f) by (%+.3f, %+.3f, %+.3f) m in the %s "
      "frame; %d of %d moves left; %.3f s -> %s/action.json\n",
      action.decision_index, d.node, d.to_goal ? "goal" : "storage", d.goal_score,
      delta[0].get<double>(), delta[1].get<double>(), delta[2].get<double>(), frame.c_str(),
      action.horizon_left, action.horizon, d.timing.total, a.out.c_str());
}

}  // namespace

void register_plan(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "plan",
      "Plan and carry out one rearrangement with NeRP (Algorithm 1): observe (render, segment, "
      "align), decide (rollouts of the selector, delta proposals, collision net, goal net), "
      "execute (teleport and settle, or the Panda: grasp, MPPI, place), until the planner stops "
      "or the horizon is spent. Prints every decision; writes into --out: plan.json (seeds, "
      "versions, config, every decision with its proposals and timing, execution and failure "
      "mode, true errors, the result), step-NN.png (current and target views, proposals, cost "
      "map and the chosen move from above), episode.png and config.yaml; with --executor panda "
      "also frames/step-NN-MMM.png (the arm from the scene camera) and plan.avi. With --current "
      "and --target instead of --data/--scene: one decision from two camera frames for a robot's "
      "loop, written as action.json (the move in the table, camera and base frames) and "
      "action.png, the session carried in --state (README \"Use it on your robot\").");
  c->add_option("--model", a->model, "Core-model run folder (config.yaml + model.safetensors)")
      ->required();
  c->add_option("--current", a->current,
                "Plan from camera frames: the current frame folder (color.png, 16-bit depth.png, "
                "camera.json with fx fy cx cy depth_scale and optionally T_base_camera; or "
                "cloud.ply or cloud.pcd in the camera frame + camera.json); makes one decision and "
                "writes "
                "action.json + action.png into --out");
  c->add_option("--target", a->target, "With --current: the target frame folder");
  c->add_option("--state", a->state,
                "With --current: session state file (JSON), read if it exists and written back: "
                "the horizon left, the failed-move memory, the table, the pending action");
  c->add_option("--last-execution", a->last_execution,
                "With --current and --state: how the last action went on the robot")
      ->check(CLI::IsMember({"ok", "failed", "none"}))
      ->capture_default_str();
  c->add_option("--collision", a->collision,
                "Collision-net run folder (config.yaml + model.safetensors)");
  c->add_option("--data", a->data, "Dataset folder (nerp datagen); views use its camera");
  c->add_option("--problem", a->problem, "Stored problem index in --data, 0-based")
      ->capture_default_str();
  c->add_option("--scene", a->scene, kSceneHelp);
  c->add_option("--out", a->out, "Output folder (created; an existing non-empty one needs --force)")
      ->required();
  c->add_flag("--force", a->force, "Replace a previous plan's files in --out");
  c->add_option("--config", a->config,
                "Plan config (e.g. configs/plan/nerp.yaml); default: built-in defaults");
  c->add_option("--seed", a->seed,
                "Seed (overrides 'seed'); with --data the episode is nerp eval's for this seed and "
                "--problem, so an eval episode can be replayed with its pictures");
  c->add_option("--executor", a->executor,
                "teleport | panda (overrides 'executor'; default: the config's, else teleport)")
      ->check(CLI::IsMember({"teleport", "panda"}));
  c->add_flag("--no-pictures", a->no_pictures, "Skip the PNGs and the video");
  c->add_flag("-q,--quiet", a->quiet, "Only warnings and errors on stderr");
  c->add_option("overrides", a->overrides,
                "Config overrides key.sub=value, e.g. planner.n_rollouts=8 episode.horizon=k+1");
  c->callback([a] {
    if (a->quiet) logging::set_level(logging::Level::kWarn);
    NERP_CHECK(a->current.empty() == a->target.empty() || !a->current.empty(),
               "--target needs --current FRAME (plan one decision from the two frames)");
    if (!a->current.empty())
      run_frame_plan(*a);
    else
      run_plan(*a);
  });
}

}  // namespace nerp::cli
