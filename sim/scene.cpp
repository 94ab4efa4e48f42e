#include "sim/scene.h"

#include <string>

#include "core/error.h"

namespace nerp::sim {

World build_world(const SceneSpec& scene, const std::vector<PlanarPose>& poses) {
  NERP_CHECK(poses.size() == scene.shapes.size(),
             "build_world: poses: expected " + std::to_string(scene.shapes.size()) +
                 " (one per object), got " + std::to_string(poses.size()));
  World w(scene.table);
  for (std::size_t k = 0; k < poses.size(); ++k) w.add(scene.shapes[k], poses[k]);
  return w;
}

}  // namespace nerp::sim
