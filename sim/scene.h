#pragma once
// A rearrangement problem: the table, the objects, and where each starts and must end.
#include <vector>

#include "sim/shape.h"
#include "sim/table.h"
#include "sim/world.h"

namespace nerp::sim {

struct SceneSpec {
  TableSpec table;
  std::vector<Shape> shapes;        // object k
  std::vector<PlanarPose> initial;  // object k's start pose
  std::vector<PlanarPose> target;   // object k's goal pose

  int size() const { return static_cast<int>(shapes.size()); }
};

// Steps against the optimum (issue 15). The scene sampler's targets permute the objects'
// initial spots (object k's goal is object sigma(k)'s start, sigma a derangement), so a goal is
// occupied until its occupant has moved. owner[k] is the object whose initial spot (x, y within
// `tolerance`, metres) object k's target is, k itself when k starts at its goal, -1 when the
// target is a free spot (hand-made scenes).
//   requires: scene.initial and scene.target hold one pose per object, tolerance >= 0.
std::vector<int> target_spot_owners(const SceneSpec& scene, double tolerance = 1e-4);

// A lower bound on the moves of any plan: every object not at its goal moves at least once,
// and every cycle of the spot permutation (A on B's goal, B on A's, or longer) needs one more
// move, to storage, before any of its objects can reach its goal. Chains ending at a free spot
// need none.
//   requires: every owner[k] is -1 or in [0, owner.size()). ensures: >= 0.
int min_moves_lower_bound(const std::vector<int>& owner);

// A World holding the scene's objects at `poses` (initial or target). Object k gets id k + 1.
World build_world(const SceneSpec& scene, const std::vector<PlanarPose>& poses);

}  // namespace nerp::sim
