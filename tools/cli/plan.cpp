// nerp plan: run the NeRP planner (Algorithm 1) on one problem, executing every decision with
// the teleport or the Panda executor, and write what it did (per-step pictures, a JSON log; with
// the Panda, frame sequences of the arm and a video).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/atomic_file.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "nn/graph_batch.h"
#include "plan/nerp_planner.h"
#include "plan/panda_executor.h"
#include "plan/panda_pictures.h"
#include "plan/plan_log.h"
#include "plan/plan_pictures.h"
#include "plan/plan_settings.h"
#include "sim/dataset_reader.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {
namespace fs = std::filesystem;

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
  long long problem = 0;
  long long seed = -1;
  bool no_pictures = false, quiet = false;
  std::vector<std::string> overrides;
};

sim::PlanarPose pose_from(const Config& o, const std::string& key) {
  const std::vector<double> v = o.require_double_list(key);
  NERP_CHECK(v.size() == 3, where(o.file(), o.path() + "." + key) +
                                ": expected [x, y, yaw_deg], got " + std::to_string(v.size()) +
                                " values");
  return {v[0], v[1], v[2] * M_PI / 180};
}

// The scene of a --scene file; `camera` set when the file gives a camera pose.
sim::SceneSpec load_scene_file(const std::string& path, std::optional<Eigen::Isometry3d>* camera) {
  const Config cfg = Config::load(path);
  sim::SceneSpec s;
  const Config t = cfg.section("table");
  s.table.size_x = t.get_double("size_x", s.table.size_x, 1e-3, 100);
  s.table.size_y = t.get_double("size_y", s.table.size_y, 1e-3, 100);
  s.table.thickness = t.get_double("thickness", s.table.thickness, 1e-4, 10);
  if (cfg.has("camera")) {
    const Config c = cfg.section("camera");
    sim::CameraPoseRanges fixed;
    const double d = c.require_double("distance", 1e-3, 100);
    const double el = c.require_double("elevation_deg", 1e-3, 90);
    const double az = c.get_double("azimuth_deg", -90, -360, 360);
    fixed.distance = {d, d};
    fixed.elevation_deg = {el, el};
    fixed.azimuth_deg = {az, az};
    fixed.look_at_jitter = 0;
    Rng unused(0);
    *camera = sim::RayCastCamera::sample_pose(fixed, unused);
  }
  const Config objects = cfg.section("objects");
  static const Eigen::Vector3f palette[] = {{0.85f, 0.15f, 0.1f}, {0.1f, 0.3f, 0.85f},
                                            {0.15f, 0.75f, 0.2f}, {0.9f, 0.8f, 0.1f},
                                            {0.6f, 0.2f, 0.7f},   {0.1f, 0.7f, 0.7f}};
  for (int k = 0; objects.has(std::to_string(k)); ++k) {
    const Config o = objects.section(std::to_string(k));
    const sim::ShapeFamily f = sim::family_from_name(o.require_string("family"));
    const std::vector<double> c = o.get_double_list(
        "color", {palette[k % 6].x(), palette[k % 6].y(), palette[k % 6].z()}, 0.0, 1.0);
    NERP_CHECK(c.size() == 3, where(cfg.file(), o.path() + ".color") + ": expected [r, g, b]");
    try {
      s.shapes.push_back(
          sim::make_shape(f, o.require_double_list("params"), Eigen::Vector3f(c[0], c[1], c[2])));
    } catch (const Error& e) {
      throw Error(where(cfg.file(), o.path() + ".params") + ": " + e.what());
    }
    s.initial.push_back(pose_from(o, "initial"));
    s.target.push_back(pose_from(o, "target"));
  }
  cfg.check_unknown_keys();
  NERP_CHECK(s.size() >= 1, path + ": objects: expected objects numbered 0, 1, ...");
  s.table.validate();
  for (const bool at_target : {false, true}) {
    const sim::World w = sim::build_world(s, at_target ? s.target : s.initial);
    for (int k = 0; k < s.size(); ++k) {
      const std::string what =
          path + ": objects." + std::to_string(k) + (at_target ? ".target" : ".initial");
      NERP_CHECK(w.on_table(k + 1), what + ": the object does not stand on the table");
      const auto hit = w.colliding_with(k + 1);
      NERP_CHECK(hit.empty(),
                 what + ": overlaps object " + std::to_string(hit.empty() ? 0 : hit[0] - 1));
    }
  }
  return s;
}

// plan.json gets the Panda's counters (plan/plan_log.cpp knows no executor).
void add_to_log(const std::string& path, const plan::PandaExecutor* panda) {
  nlohmann::json j = nlohmann::json::parse(read_file(path));
  if (panda)
    j["panda"] = {{"control_steps", panda->stats().control_steps},
                  {"line_steps", panda->stats().line_steps},
                  {"net_pairs", panda->stats().net_pairs},
                  {"mppi_seconds", panda->stats().mppi_seconds}};
  atomic_write(path, j.dump(2) + "\n");
}

void run_plan(const Args& a) {
  NERP_CHECK(a.data.empty() != a.scene.empty(),
             "give exactly one of --data DIR (with --problem I) and --scene FILE");
  Config resolved;
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  if (!a.executor.empty()) ov.push_back("executor=" + a.executor);
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov, &resolved);
  configure_runtime(st.planner.threads);
  if (st.planner.collision == plan::CollisionMode::kNet)
    NERP_CHECK(
        !a.collision.empty(),
        "--collision RUN is required (a collision-net run folder), or planner.collision=none");

  // The problem.
  sim::SceneSpec scene;
  Eigen::Isometry3d camera_pose;
  std::string source;
  if (!a.data.empty()) {
    sim::DatasetReader data(a.data);
    NERP_CHECK(a.problem >= 0 && a.problem < data.size(),
               "--problem " + std::to_string(a.problem) + ": out of range, " + a.data + " holds " +
                   std::to_string(data.size()) + " problems (0.." +
                   std::to_string(data.size() - 1) + ")");
    const sim::Problem p = data.load(a.problem);
    NERP_CHECK(!p.observations.empty(), a.data + ": problem " + std::to_string(a.problem) +
                                            " has no observations (no camera pose)");
    scene = p.scene;
    camera_pose = p.observations[0].camera_pose;
    // The views the model was trained on: the dataset's own camera, as rendered.
    st.episode.view.camera = data.manifest().camera;
    st.episode.view.render_scale = 1.0;
    source = "dataset " + a.data;
  } else {
    std::optional<Eigen::Isometry3d> fixed;
    scene = load_scene_file(a.scene, &fixed);
    Rng pose_rng = Rng(st.seed).split("camera");
    camera_pose = fixed ? *fixed : sim::RayCastCamera::sample_pose(st.episode.poses, pose_rng);
    source = "scene " + a.scene;
  }
  NERP_CHECK(scene.size() <= nn::GraphBatch::kMaxObjects,
             "the scene has " + std::to_string(scene.size()) +
                 " objects; the model supports at most " +
                 std::to_string(nn::GraphBatch::kMaxObjects));

  // The networks and the planner.
  const auto models = plan::ModelBundle::load(
      a.model, st.planner.collision == plan::CollisionMode::kNet ? a.collision : "",
      st.planner.collision_points);
  plan::NerpPlanner planner(st.planner, models->planner_model(), models->collision_model());
  plan::TeleportExecutor teleport(st.teleport);
  std::unique_ptr<plan::PandaExecutor> panda;
  if (st.executor == "panda") {
    st.panda.record_frames = !a.no_pictures;
    // The same u_ξ as the planner's (null with planner.collision none: arm/scene checks only).
    panda = std::make_unique<plan::PandaExecutor>(st.panda, models->collision_model());
  }
  plan::Executor& executor = panda ? static_cast<plan::Executor&>(*panda) : teleport;
  fs::create_directories(a.out);
  atomic_write((fs::path(a.out) / "config.yaml").string(), resolved.dump());
  std::printf("%s: %s, executor %s, %s%s, %d objects; %s\n", version_string().c_str(),
              planner.name().c_str(), executor.name().c_str(), source.c_str(),
              a.data.empty() ? "" : (" problem " + std::to_string(a.problem)).c_str(), scene.size(),
              st.planner.summary().c_str());
  const sim::CameraIntrinsics view_camera =
      st.episode.view.camera.scaled(st.episode.view.render_scale);
  std::unique_ptr<plan::PandaPictureWriter> frames;
  if (panda && !a.no_pictures) {
    plan::PandaPictureParams pp;
    pp.video = (fs::path(a.out) / "plan.avi").string();
    frames = std::make_unique<plan::PandaPictureWriter>(scene, view_camera, camera_pose,
                                                        (fs::path(a.out) / "frames").string(), pp);
  }

  std::vector<nlohmann::json> perception;  // per step, for the log
  std::vector<Eigen::Isometry3d> before;
  for (const sim::PlanarPose& p : scene.initial) before.push_back(p.isometry());
  int index = 0;
  auto observer = [&](const plan::EpisodeStep& s, const plan::Perceived* per,
                      const sim::World& world) {
    ++index;
    perception.push_back(per ? plan::perception_to_json(*per) : nlohmann::json());
    const plan::Decision& d = s.decision;
    std::printf(
        "step %2d  object %2d (node %2d)  delta (%+.3f, %+.3f) m  %-7s  goal score %.2f  "
        "plan %.3f s  %s  true error %.4f m\n",
        index, s.object, d.node, d.delta.x(), d.delta.y(),
        d.node < 0   ? "-"
        : d.to_goal  ? "goal"
        : d.fallback ? "storage (fallback)"
                     : "storage",
        d.goal_score, d.timing.total,
        s.execution.ok ? "executed"
        : s.execution.mode == plan::FailureMode::kNone
            ? ("FAILED (" + s.execution.failure + ")").c_str()
            : ("FAILED (" + plan::to_string(s.execution.mode) + ": " + s.execution.failure + ")")
                  .c_str(),
        s.true_error);
    std::fflush(stdout);
    std::vector<Eigen::Isometry3d> after = plan::object_poses(world, scene.size());
    // frames() is the last execute's: only a step that reached the executor has its own.
    if (frames && s.object >= 0)
      frames->write_step(index, panda->robot(), before, after, panda->frames());
    if (!a.no_pictures) {
      plan::StepPicture pic;
      pic.scene = &scene;
      pic.before = before;
      pic.after = after;
      pic.step = &s;
      pic.perceived = per;
      pic.camera = view_camera;
      pic.index = index;
      char name[32];
      std::snprintf(name, sizeof name, "step-%02d.png", index);
      plan::write_step_picture(pic, (fs::path(a.out) / name).string());
    }
    before = std::move(after);
  };

  // With --data the episode's stream is nerp eval's, Rng(seed).split(problem), so that
  // `nerp plan --seed S --problem I` replays the episode eval recorded for seed S, problem I.
  Rng rng =
      a.data.empty() ? Rng(st.seed) : Rng(st.seed).split(static_cast<std::uint64_t>(a.problem));
  const plan::EpisodeResult r =
      plan::run_episode(scene, camera_pose, planner, executor, st.episode, rng, observer);
  if (frames) {
    frames->finish();
    if (frames->video_frames() > 0)
      std::printf("frames: %d PNGs in %s/frames, video %s/plan.avi (%d frames)\n",
                  frames->pngs_written(), a.out.c_str(), a.out.c_str(), frames->video_frames());
    else
      std::printf("frames: %d PNGs in %s/frames (no video: %s)\n", frames->pngs_written(),
                  a.out.c_str(), frames->video_error().c_str());
  }

  plan::PlanLogInfo info;
  info.planner = planner.name();
  info.executor = executor.name();
  info.model_dir = a.model;
  info.collision_dir = models->collision ? a.collision : "";
  info.source = source;
  info.problem = a.data.empty() ? -1 : a.problem;
  info.seed = st.seed;
  info.config_yaml = resolved.dump();
  info.camera = st.episode.view.camera.scaled(st.episode.view.render_scale);
  info.camera_pose = camera_pose;
  info.perception = std::move(perception);
  const std::string log = (fs::path(a.out) / "plan.json").string();
  plan::write_plan_log(log, info, scene, r, st.episode.thresholds);
  if (panda) add_to_log(log, panda.get());
  if (!a.no_pictures)
    plan::write_episode_picture(scene, before, r, (fs::path(a.out) / "episode.png").string());
  if (r.end_reason == plan::EndReason::kNoObjectPerceived && r.steps.empty())
    throw Error("the current observation shows no objects that match the target view " +
                std::string("(segmentation ") +
                graph::to_string(st.episode.perception.segmentation.method) +
                "); nothing to plan (log: " + log + ")");

  std::vector<double> secs = r.decision_seconds;
  std::sort(secs.begin(), secs.end());
  const double median = secs.empty() ? 0 : secs[secs.size() / 2];
  std::string success;
  for (std::size_t k = 0; k < st.episode.thresholds.size(); ++k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%.0f mm: %s", k ? ", " : "", 1000 * st.episode.thresholds[k],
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
      r.horizon, success.c_str(), r.final_error, r.max_error, median, a.out.c_str());
  if (panda) {
    const plan::PandaStats& ps = panda->stats();
    std::printf(
        "panda: %lld control steps (+%lld interpolated), %.3f s in MPPI (%.1f ms per step), "
        "%lld net pairs\n",
        static_cast<long long>(ps.control_steps), static_cast<long long>(ps.line_steps),
        ps.mppi_seconds,
        ps.control_steps ? 1000 * ps.mppi_seconds / static_cast<double>(ps.control_steps) : 0.0,
        static_cast<long long>(ps.net_pairs));
  }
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
      "also frames/step-NN-MMM.png (the arm from the scene camera) and plan.avi.");
  c->add_option("--model", a->model, "Core-model run folder (config.yaml + model.safetensors)")
      ->required();
  c->add_option("--collision", a->collision,
                "Collision-net run folder (config.yaml + model.safetensors)");
  c->add_option("--data", a->data, "Dataset folder (nerp datagen); views use its camera");
  c->add_option("--problem", a->problem, "Stored problem index in --data, 0-based")
      ->capture_default_str();
  c->add_option("--scene", a->scene, kSceneHelp);
  c->add_option("--out", a->out, "Output folder (created)")->required();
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
    run_plan(*a);
  });
}

}  // namespace nerp::cli
