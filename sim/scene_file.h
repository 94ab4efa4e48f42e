#pragma once
// Scene files: a hand-written problem (`nerp plan --scene FILE`) in YAML,
//   table: {size_x: 0.8, size_y: 0.6, thickness: 0.04}
//   camera: {distance: 0.9, elevation_deg: 60, azimuth_deg: -90}   # optional
//   objects:            # numbered from 0; poses [x, y, yaw_deg] on the table (centre origin)
//     0: {family: box, params: [0.07, 0.06, 0.08], color: [0.85, 0.15, 0.1],
//         initial: [-0.1, 0.0, 0], target: [0.1, 0.0, 0]}
// Families and their params are sim/shape.h's (make_shape); a missing colour comes from a
// palette of six by object number.
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "sim/scene.h"

namespace nerp::sim {

// The scene of the file at `path`; `camera` (when non-null) is set to the camera pose the file
// gives, nullopt when it gives none.
// ensures: at least one object, every object on the table and clear of the others, at its
//          initial and at its target pose.
// throws:  nerp::Error naming the file and key (unknown keys included) or the object at fault.
SceneSpec load_scene_file(const std::string& path, std::optional<Eigen::Isometry3d>* camera);

}  // namespace nerp::sim
