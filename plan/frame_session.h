#pragma once
// Planning from camera frames: a robot's loop (docs/design.md §15). The target frame is
// perceived once (the table estimated in it, its objects segmented); then every current frame
// gives one decision of Algorithm 1, whose action is reported in the table's, the current
// camera's and (with T_base_camera) the robot base's frame. What must carry from one decision
// to the next (the horizon left, the failed-move memory, the last action's result, the
// table) is a SessionState, which `nerp plan --state FILE` keeps in a JSON file and `nerp
// serve` and the Python module keep per session.
//
// Frames of reference. Both frames' clouds go into the table frame estimated from the target
// frame. With T_base_camera in both frames, the current camera may stand anywhere (on the arm);
// without it in either, the camera is assumed fixed between the two frames. One frame with the
// pose and the other without is an error.
#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/observed_cloud.h"
#include "plan/nerp_planner.h"
#include "plan/plan_settings.h"
#include "sim/frame_folder.h"

namespace nerp::plan {

struct ModelBundle;

// A frame folder as a camera gives it: color.png + depth.png + camera.json
// (sim::read_frame_folder), or cloud.ply or cloud.pcd (x, y, z in the camera frame, metres;
// colour optional; graph/cloud_file.h) + camera.json, whose intrinsics place each point on its
// pixel (the nearest point where several fall on one; depth_scale is not needed). Planning then
// works the same on all three.
// throws: nerp::Error naming the file, as read_frame_folder, for a cloud with no point in
//         front of the camera and inside its image, and for a folder with both clouds.
sim::CameraFrame read_frame(const std::string& dir);

// The cloud of a camera frame in the camera's own frame (OpenCV axes), every pixel with a
// depth reading, colours in [0, 1], no instance ids.
graph::ObservedCloud frame_cloud(const sim::CameraFrame& frame);

// The frame at every stride-th pixel of every stride-th row (stride >= 1), its intrinsics
// scaled to match. Readings are kept, not averaged (no mixed depths across object edges).
sim::CameraFrame decimated(const sim::CameraFrame& frame, int stride);

// The robot's report on the last action handed out.
enum class LastExecution { kNone, kOk, kFailed };
// "none" | "ok" | "failed"; throws nerp::Error naming `what` and the value otherwise.
LastExecution parse_last_execution(const std::string& name, const std::string& what);

// What one decision leaves for the next.
struct SessionState {
  std::uint64_t seed = 0;  // decision d draws from Rng(seed).split(d)
  int decisions = 0;       // decisions made (actions handed out and stops)
  int horizon = -1;        // the budget h of the first decision (2|K| or |K| + 1), -1 before
  int horizon_left = -1;   // h now; spent by an action that executed, given back by a failure
  int actions = 0;         // actions that were executed or failed
  int failed_in_row = 0;
  // The last action handed out, until --last-execution reports on it: its node's p_t and
  // p_t + δ, table frame.
  std::optional<FailedMove> pending;
  std::vector<FailedMove> failed_moves;  // failed since the last successful execution
  // The table estimated from the target frame at the first decision, kept so that every
  // decision plans in the same frame (frame_from_table: target camera <- table).
  std::optional<PerceivedTable> table;
  // FrameTarget::digest of the target frame the session plans towards ("" before the first
  // decision): a state file given with another target frame is refused, not silently reused.
  std::string target;

  nlohmann::json to_json() const;
  // throws: nerp::Error "<what>: ..." naming the key that is missing or malformed.
  static SessionState from_json(const nlohmann::json& j, const std::string& what);
};

// The target frame, perceived once.
struct FrameTarget {
  PerceivedTable table;  // frame_from_table: target camera <- table
  std::optional<Eigen::Isometry3d> base_from_table;
  Eigen::Isometry3d table_from_camera = Eigen::Isometry3d::Identity();
  sim::CameraIntrinsics camera;
  PerceivedTarget perceived;  // segments in the table frame
  sim::RgbImage rgb;          // (H * W, 3) for pictures
  std::string digest;         // SHA-256 of the frame's intrinsics, pose, depth and colour
};

// One decision, with what it was made from.
struct FrameAction {
  Decision decision;    // table frame
  Perceived perceived;  // the current frame's perception, table frame
  int decision_index = 0;
  int horizon = 0, horizon_left = 0;  // h when the decision was made
  // current camera <- table, and base <- table when the frames carry T_base_camera.
  Eigen::Isometry3d camera_from_table = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> base_from_table;
  sim::CameraIntrinsics camera;  // the current frame's
  sim::RgbImage rgb;             // the current frame's (H * W, 3)
  double top_band = 0.01;        // metres: the band of the object's reported top

  bool stop() const { return decision.stop; }
};

// The NeRP planner over loaded networks, deciding from frames. One instance per thread: the
// planner keeps per-decision scratch.
class FramePlanner {
 public:
  // model, collision: run or model folders (collision may be empty with planner.collision
  // none). throws: nerp::Error naming the folder or file, or a perception setting that frames
  // cannot serve (oracle segmentation or alignment: frames carry no instance ids).
  FramePlanner(const std::string& model, const std::string& collision, PlanSettings settings);
  ~FramePlanner();

  const PlanSettings& settings() const { return settings_; }
  // "core <hash>, collision <hash>" of the model folders (model_folder_hash).
  const nlohmann::json& model_hashes() const { return hashes_; }

  // The stride at which a frame is perceived: frames are decimated to about the planning
  // resolution, episode.camera.width x episode.render_scale pixels wide (the density the
  // networks and the segmentation were trained and tuned at; a 640 x 480 camera -> 2).
  int stride_for(const sim::CameraFrame& frame) const;

  // The table (estimated, or state's when given) and the target's segments.
  // throws: nerp::Error "<what>: ..." when no table plane is found or the frame is empty.
  FrameTarget perceive_target(const sim::CameraFrame& target, const std::string& what,
                              const std::optional<PerceivedTable>& table = std::nullopt) const;

  // Applies `last` to state (pending action ok: h - 1, episode.failed_moves forgotten as the
  // episode runner does; failed: remembered,
  // h kept), perceives `current` against the target and decides. A stop (the scene matches,
  // nothing perceived, the budget spent, too many failures in a row) is an action with
  // stop() true and the reason in decision.reason.
  // throws: nerp::Error for a bad frame (naming `what`), frames of mixed pose information, a
  //         pending action without a report (last kNone), or a report without a pending action.
  FrameAction decide(const FrameTarget& target, const sim::CameraFrame& current,
                     const std::string& what, SessionState& state, LastExecution last);

 private:
  PlanSettings settings_;
  std::unique_ptr<ModelBundle> models_;
  std::unique_ptr<NerpPlanner> planner_;
  nlohmann::json hashes_;
};

// action.json: the chosen object (its current segment's points in the camera frame, centroid
// and top in the table, camera and base frames), goal or storage, δ and the destination in each
// frame, the cost map's ranked placement points, the goal score, the imagined rest of the plan,
// every node's p_t and p_T, the table, the horizon, timings, the nerp version and model hashes.
nlohmann::json action_to_json(const FrameAction& action, const FrameTarget& target,
                              const nlohmann::json& model_hashes);

}  // namespace nerp::plan
