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

// A World holding the scene's objects at `poses` (initial or target). Object k gets id k + 1.
World build_world(const SceneSpec& scene, const std::vector<PlanarPose>& poses);

}  // namespace nerp::sim
