#pragma once
// The paper's model-based expert (V-A): it knows every object's id, pose and geometry and checks
// collisions with Bullet. Until every object is at its goal or the step limit (NeRP's horizon,
// 2N) is reached: pick a random object not at its goal; while its goal is occupied, move an
// occupant to a random feasible storage spot; then move the object to its goal. Its steps are
// the supervision for NeRP's training (paper IV-D).
#include <Eigen/Core>

#include <vector>

#include "core/rng.h"
#include "sim/scene.h"
#include "sim/scene_sampler.h"

namespace nerp::sim {

struct ExpertStep {
  int object = 0;                                         // index into SceneSpec::shapes
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // (dx, dy, dz), table frame, metres
  double yaw_change = 0;                                  // radians, wrapped to (-pi, pi]
  bool to_goal = false;                                   // false: a move to storage
  PlanarPose from, to;
};

struct ExpertParams {
  int max_steps = 0;           // 0: 2N, NeRP's horizon in simulation
  double storage_gap = 0.01;   // clearance of a storage spot from every object (metres)
  double edge_margin = 0.01;   // clearance of a storage spot from the table edge
  int storage_attempts = 200;  // random spots tried before a storage move is given up
  // false: the picked object stays picked until it reaches its goal (a 2-object swap always
  // takes 3 moves). true: a new random object is picked after every move, the most literal
  // reading of the paper; it wastes moves (a swap takes 3 or 4).
  bool reselect_each_step = false;
};

struct ExpertResult {
  bool success = false;  // every object ended at its goal within max_steps
  std::vector<ExpertStep> steps;
  std::vector<PlanarPose> final_poses;  // object k's pose after the last step
};

// One storage move of the expert, also used by plan/'s expert policy: a random pose for World
// object `j` (keeping its yaw) on the table, clear of every other object where it stands now
// and of object `i` placed at `goal_i`. Leaves j there and returns true, or restores j and
// returns false after params.storage_attempts tries. i is put back at its planar pose.
bool move_to_storage(World& w, int j, int i, const PlanarPose& goal_i, const ExpertParams& params,
                     Rng& rng);

// Solves one problem. Deterministic given rng's state. Throws nerp::Error on bad params.
ExpertResult solve_with_expert(const SceneSpec& scene, Rng& rng, const ExpertParams& params = {});

struct ExpertEvaluation {
  int problems = 0;  // problems solved by the expert (attempted)
  int skipped = 0;   // problems the sampler could not make
  int successes = 0;
  double success_rate = 0;  // successes / problems
  double mean_steps = 0;    // over successful problems
  double std_steps = 0;
};

// Samples `count` problems (problem k from rng.split(k), so a run's problems do not depend on
// each other) and runs the expert on each.
ExpertEvaluation evaluate_expert(const SceneSamplerParams& scenes, int count, const Rng& rng,
                                 const ExpertParams& params = {});

}  // namespace nerp::sim
