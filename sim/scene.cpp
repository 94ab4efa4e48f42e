#include "sim/scene.h"

#include <cmath>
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

std::vector<int> target_spot_owners(const SceneSpec& scene, double tolerance) {
  const std::size_t n = scene.shapes.size();
  NERP_CHECK(scene.initial.size() == n && scene.target.size() == n && tolerance >= 0,
             "target_spot_owners: expected one initial and one target pose per object and a "
             "tolerance >= 0");
  std::vector<int> owner(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    double best = tolerance;
    for (std::size_t j = 0; j < n; ++j) {
      const double d = std::hypot(scene.target[k].x - scene.initial[j].x,
                                  scene.target[k].y - scene.initial[j].y);
      if (d <= best) best = d, owner[k] = static_cast<int>(j);
    }
  }
  return owner;
}

int min_moves_lower_bound(const std::vector<int>& owner) {
  const int n = static_cast<int>(owner.size());
  for (const int o : owner)
    NERP_CHECK(o >= -1 && o < n, "min_moves_lower_bound: owner " + std::to_string(o) +
                                     " out of range for " + std::to_string(n) + " objects");
  int moves = 0;
  // Walk k -> owner[k] from every object: a walk that comes back to an object of its own walk
  // closes a cycle; 0 unvisited, 1 on the current walk, 2 done.
  std::vector<int> state(owner.size(), 0);
  for (int k = 0; k < n; ++k) {
    if (owner[static_cast<std::size_t>(k)] != k) moves += 1;
    int v = k;
    std::vector<int> walk;
    while (v >= 0 && state[static_cast<std::size_t>(v)] == 0) {
      state[static_cast<std::size_t>(v)] = 1;
      walk.push_back(v);
      v = owner[static_cast<std::size_t>(v)];
    }
    // A cycle through objects of this walk, unless it is an object at its own goal.
    if (v >= 0 && state[static_cast<std::size_t>(v)] == 1 &&
        owner[static_cast<std::size_t>(v)] != v)
      moves += 1;
    for (const int w : walk) state[static_cast<std::size_t>(w)] = 2;
  }
  return moves;
}

}  // namespace nerp::sim
