#pragma once
// Pictures of a planned episode for people, in the spirit of the paper's Fig. 4-6.
//
// Per step (step-NN.png): the current and the target camera views on top; below, the table from
// above with every object's true footprint before the step (filled) and its target (outlined),
// the perceived nodes (dot: now, cross: target, grey line: the error left), the selected node's
// proposals (green circles: accepted, red crosses: rejected: off the table or colliding), the
// cost map (Algorithm 1 lines 34-38: placement points, bright = cheap) and the chosen move
// (arrow: green goal move, orange storage move; the object's pose after it outlined in black).
// Summary (episode.png): the initial arrangement with every executed move as a numbered arrow,
// and the final arrangement against the targets.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "plan/episode.h"
#include "plan/frame_session.h"
#include "sim/camera.h"

namespace nerp::plan {

struct StepPicture {
  const sim::SceneSpec* scene = nullptr;
  std::vector<Eigen::Isometry3d> before;  // (K) true poses before the step
  std::vector<Eigen::Isometry3d> after;   // (K) true poses after it
  const EpisodeStep* step = nullptr;
  const Perceived* perceived = nullptr;  // the perception the decision was made on (may be null)
  sim::CameraIntrinsics camera;          // the episode's camera (rendered at least 480 wide)
  int index = 0;                         // step number shown
};

// throws: nerp::Error naming the file when it cannot be written.
void write_step_picture(const StepPicture& picture, const std::string& path);

// final_poses (K): true poses at the end.
void write_episode_picture(const sim::SceneSpec& scene,
                           const std::vector<Eigen::Isometry3d>& final_poses,
                           const EpisodeResult& result, const std::string& path);

// action.png of a decision from camera frames (`nerp plan --current --target`): the current
// frame (left) with every segment tinted in its own colour, the chosen object outlined, the move
// as an arrow to its destination (green goal, orange storage) and the cost map's placement
// points, all projected with the frame's camera; the target frame (right) with its segments and
// the chosen node's target segment outlined; a caption with the decision.
// throws: nerp::Error naming the file when it cannot be written.
void write_frame_action_picture(const FrameAction& action, const FrameTarget& target,
                                const std::string& path);

// (K) the World poses of a scene's objects (World id k + 1).
std::vector<Eigen::Isometry3d> object_poses(const sim::World& world, int num_objects);

}  // namespace nerp::plan
