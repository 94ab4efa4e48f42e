#pragma once
// Moving what perception saw and what the planner chose from one frame to another
// (docs/design.md §15). The planner works in the table frame it perceived; the executor and the
// pictures of a simulated episode work in the simulator's world frame, and a robot wants the
// action in its camera's and its base's frames. Positions move with the whole transform,
// translations (δ) with its rotation only.
#include <Eigen/Geometry>

#include "plan/perception.h"
#include "plan/policy.h"

namespace nerp::plan {

// Every node's clouds (current, target, segments') and positions [p_t, p_T] in the frame `to`,
// given to_from: from -> to. The alignment, the node -> segment maps and node_object are kept.
Perceived transformed(const Perceived& perceived, const Eigen::Isometry3d& to_from);

// delta and the proposals rotated, the placement points moved; scores and reasons kept.
Decision transformed(const Decision& decision, const Eigen::Isometry3d& to_from);

// A translation (3) in frame `to`.
inline Vec3 rotated(const Vec3& delta, const Eigen::Isometry3d& to_from) {
  return (to_from.linear() * delta.cast<double>()).cast<float>();
}

}  // namespace nerp::plan
