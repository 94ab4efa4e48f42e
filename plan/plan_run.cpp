#include "plan/plan_run.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/runtime.h"
#include "nn/graph_batch.h"
#include "plan/model_bundle.h"
#include "plan/nerp_planner.h"
#include "plan/panda_pictures.h"
#include "plan/plan_log.h"
#include "plan/plan_pictures.h"
#include "sim/dataset_reader.h"
#include "sim/scene_file.h"

namespace nerp::plan {
namespace {
namespace fs = std::filesystem;

struct Problem {
  sim::SceneSpec scene;
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
  std::string source;  // "dataset DIR" or "scene FILE"
};

// The stored problem o.problem of o.data (its first camera pose and, in st, its camera as
// rendered), or the scene file o.scene (its camera, else one drawn from st.episode.poses).
Problem load_problem(const PlanRunOptions& o, PlanSettings& st) {
  Problem out;
  if (!o.data.empty()) {
    sim::DatasetReader data(o.data);
    NERP_CHECK(o.problem >= 0 && o.problem < data.size(),
               "--problem " + std::to_string(o.problem) + ": out of range, " + o.data + " holds " +
                   std::to_string(data.size()) + " problems (0.." +
                   std::to_string(data.size() - 1) + ")");
    const sim::Problem p = data.load(o.problem);
    NERP_CHECK(!p.observations.empty(), o.data + ": problem " + std::to_string(o.problem) +
                                            " has no observations (no camera pose)");
    out.scene = p.scene;
    out.camera_pose = p.observations[0].camera_pose;
    // The views the model was trained on: the dataset's own camera, as rendered.
    st.episode.view.camera = data.manifest().camera;
    st.episode.view.render_scale = 1.0;
    out.source = "dataset " + o.data;
  } else {
    std::optional<Eigen::Isometry3d> fixed;
    out.scene = sim::load_scene_file(o.scene, &fixed);
    Rng pose_rng = Rng(st.seed).split("camera");
    out.camera_pose = fixed ? *fixed : sim::RayCastCamera::sample_pose(st.episode.poses, pose_rng);
    out.source = "scene " + o.scene;
  }
  NERP_CHECK(out.scene.size() <= nn::GraphBatch::kMaxObjects,
             "the scene has " + std::to_string(out.scene.size()) +
                 " objects; the model supports at most " +
                 std::to_string(nn::GraphBatch::kMaxObjects));
  return out;
}

std::string step_line(int index, const EpisodeStep& s) {
  const Decision& d = s.decision;
  char head[256], tail[64];
  std::snprintf(head, sizeof head,
                "step %2d  object %2d (node %2d)  delta (%+.3f, %+.3f) m  %-7s  goal score %.2f  "
                "plan %.3f s  ",
                index, s.object, d.node, d.delta.x(), d.delta.y(),
                d.node < 0   ? "-"
                : d.to_goal  ? "goal"
                : d.fallback ? "storage (fallback)"
                             : "storage",
                d.goal_score, d.timing.total);
  std::snprintf(tail, sizeof tail, "  true error %.4f m\n", s.true_error);
  // The failure message can be long (a grasp summary): appended, not formatted.
  const std::string outcome =
      s.execution.ok ? "executed"
      : s.execution.mode == FailureMode::kNone
          ? "FAILED (" + s.execution.failure + ")"
          : "FAILED (" + to_string(s.execution.mode) + ": " + s.execution.failure + ")";
  return head + outcome + tail;
}

// The episode observer: prints each step, keeps its perception for the log, writes its
// pictures (and the Panda's frames of the step).
class StepRecorder {
 public:
  StepRecorder(const Problem& problem, const sim::CameraIntrinsics& camera, const std::string& out,
               bool pictures, const PandaExecutor* panda, PandaPictureWriter* frames)
      : problem_(problem),
        camera_(camera),
        out_(out),
        pictures_(pictures),
        panda_(panda),
        frames_(frames) {
    for (const sim::PlanarPose& p : problem.scene.initial) before_.push_back(p.isometry());
  }

  void operator()(const EpisodeStep& s, const Perceived* per, const sim::World& world) {
    ++index_;
    perception_.push_back(per ? perception_to_json(*per) : nlohmann::json());
    std::fputs(step_line(index_, s).c_str(), stdout);
    std::fflush(stdout);
    std::vector<Eigen::Isometry3d> after = object_poses(world, problem_.scene.size());
    // frames() is the last execute's: only a step that reached the executor has its own.
    if (frames_ && s.object >= 0)
      frames_->write_step(index_, panda_->robot(), before_, after, panda_->frames());
    if (pictures_) write_picture(s, per, after);
    before_ = std::move(after);
  }

  std::vector<nlohmann::json>& perception() { return perception_; }
  const std::vector<Eigen::Isometry3d>& poses() const { return before_; }  // the last step's

 private:
  void write_picture(const EpisodeStep& s, const Perceived* per,
                     const std::vector<Eigen::Isometry3d>& after) const {
    StepPicture pic;
    pic.scene = &problem_.scene;
    pic.before = before_;
    pic.after = after;
    pic.step = &s;
    pic.perceived = per;
    pic.camera = camera_;
    pic.index = index_;
    char name[32];
    std::snprintf(name, sizeof name, "step-%02d.png", index_);
    write_step_picture(pic, (fs::path(out_) / name).string());
  }

  const Problem& problem_;
  sim::CameraIntrinsics camera_;
  std::string out_;
  bool pictures_;
  const PandaExecutor* panda_;
  PandaPictureWriter* frames_;
  std::vector<nlohmann::json> perception_;
  std::vector<Eigen::Isometry3d> before_;
  int index_ = 0;
};

// plan.json gets the Panda's counters (plan/plan_log.cpp knows no executor).
void add_to_log(const std::string& path, const PandaStats& s) {
  nlohmann::json j = nlohmann::json::parse(read_file(path));
  j["panda"] = {{"control_steps", s.control_steps},
                {"line_steps", s.line_steps},
                {"net_pairs", s.net_pairs},
                {"mppi_seconds", s.mppi_seconds},
                {"guarded_releases", s.guarded_releases}};
  atomic_write(path, j.dump(2) + "\n");
}

void report_frames(const PandaPictureWriter& frames, const std::string& out) {
  if (frames.video_frames() > 0)
    std::printf("frames: %d PNGs in %s/frames, video %s/plan.avi (%d frames)\n",
                frames.pngs_written(), out.c_str(), out.c_str(), frames.video_frames());
  else
    std::printf("frames: %d PNGs in %s/frames (no video: %s)\n", frames.pngs_written(), out.c_str(),
                frames.video_error().c_str());
}

// The output folder holds this plan only: a previous plan's step pictures would otherwise sit
// beside the new ones. --force removes what a plan writes (nothing else) before starting.
void prepare_out(const std::string& out, bool force) {
  if (!fs::exists(out)) return;
  NERP_CHECK(fs::is_directory(out), "--out " + out + ": exists and is not a folder");
  if (fs::is_empty(out)) return;
  NERP_CHECK(force, "--out " + out +
                        ": the folder exists and is not empty (a previous plan's files would mix "
                        "with this one's); choose another, or pass --force to replace them");
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    const bool step_png = name.starts_with("step-") && name.ends_with(".png");
    if (step_png || name == "plan.json" || name == "config.yaml" || name == "episode.png" ||
        name == "plan.avi" || name == "frames")
      fs::remove_all(e.path());
  }
}

}  // namespace

PlanRunResult run_plan(const PlanRunOptions& o, PlanSettings& st, const Config& resolved) {
  NERP_CHECK(o.data.empty() != o.scene.empty(),
             "give exactly one of --data DIR (with --problem I) and --scene FILE");
  prepare_out(o.out, o.force);
  configure_runtime(st.planner.threads);
  const bool use_net = st.planner.collision == CollisionMode::kNet;
  NERP_CHECK(!use_net || !o.collision.empty(),
             "--collision RUN is required (a collision-net run folder), or planner.collision=none");
  const Problem problem = load_problem(o, st);

  // The networks, the planner and the executor.
  const auto models =
      ModelBundle::load(o.model, use_net ? o.collision : "", st.planner.collision_points);
  NerpPlanner planner(st.planner, models->planner_model(), models->collision_model());
  TeleportExecutor teleport(st.teleport);
  std::unique_ptr<PandaExecutor> panda;
  if (st.executor == "panda") {
    st.panda.record_frames = o.pictures;
    // The same u_ξ as the planner's (null with planner.collision none: arm/scene checks only).
    panda = std::make_unique<PandaExecutor>(st.panda, models->collision_model());
  }
  Executor& executor = panda ? static_cast<Executor&>(*panda) : teleport;
  fs::create_directories(o.out);
  atomic_write((fs::path(o.out) / "config.yaml").string(), resolved.dump());
  std::printf("%s: %s, executor %s, %s%s, %d objects; %s\n", version_string().c_str(),
              planner.name().c_str(), executor.name().c_str(), problem.source.c_str(),
              o.data.empty() ? "" : (" problem " + std::to_string(o.problem)).c_str(),
              problem.scene.size(), st.planner.summary().c_str());
  const sim::CameraIntrinsics view_camera =
      st.episode.view.camera.scaled(st.episode.view.render_scale);
  std::unique_ptr<PandaPictureWriter> frames;
  if (panda && o.pictures) {
    PandaPictureParams pp;
    pp.video = (fs::path(o.out) / "plan.avi").string();
    frames = std::make_unique<PandaPictureWriter>(problem.scene, view_camera, problem.camera_pose,
                                                  (fs::path(o.out) / "frames").string(), pp);
  }

  StepRecorder recorder(problem, view_camera, o.out, o.pictures, panda.get(), frames.get());
  Rng rng =
      o.data.empty() ? Rng(st.seed) : Rng(st.seed).split(static_cast<std::uint64_t>(o.problem));
  PlanRunResult result;
  result.episode =
      run_episode(problem.scene, problem.camera_pose, planner, executor, st.episode, rng,
                  [&](const EpisodeStep& s, const Perceived* per, const sim::World& w) {
                    recorder(s, per, w);
                  });
  if (frames) {
    frames->finish();
    report_frames(*frames, o.out);
  }

  PlanLogInfo info;
  info.planner = planner.name();
  info.executor = executor.name();
  info.model_dir = o.model;
  info.collision_dir = models->collision ? o.collision : "";
  info.source = problem.source;
  info.problem = o.data.empty() ? -1 : o.problem;
  info.seed = st.seed;
  info.config_yaml = resolved.dump();
  info.camera = view_camera;
  info.camera_pose = problem.camera_pose;
  info.perception = std::move(recorder.perception());
  result.log = (fs::path(o.out) / "plan.json").string();
  write_plan_log(result.log, info, problem.scene, result.episode, st.episode.thresholds);
  if (panda) {
    result.used_panda = true;
    result.panda = panda->stats();
    add_to_log(result.log, result.panda);
  }
  if (o.pictures)
    write_episode_picture(problem.scene, recorder.poses(), result.episode,
                          (fs::path(o.out) / "episode.png").string());
  if (result.episode.end_reason == EndReason::kNoObjectPerceived && result.episode.steps.empty())
    throw Error("the current observation shows no objects that match the target view " +
                std::string("(segmentation ") +
                graph::to_string(st.episode.perception.segmentation.method) +
                "); nothing to plan (log: " + result.log + ")");
  return result;
}

}  // namespace nerp::plan
