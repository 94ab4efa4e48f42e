#pragma once
// One stored rearrangement problem of a nerp dataset: the scene, the expert's solution, and what
// the camera saw (segmented object clouds) before, at the target, and after every expert step.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "core/tensor.h"
#include "sim/expert_planner.h"
#include "sim/scene.h"

namespace nerp::sim {

// The segmented clouds of one view. Oracle segmentation (the renderer's instance mask), so
// instance id k + 1 is object k of the scene; objects the camera does not see are absent.
struct Observation {
  enum class Kind : std::uint8_t { kInitial = 0, kTarget = 1, kAfterStep = 2 };
  Kind kind = Kind::kInitial;
  int step = -1;  // kAfterStep: index of the expert step just executed; else -1
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // camera -> table frame
  std::vector<std::int32_t> instance_ids;                         // (K) ascending, >= 1
  std::vector<std::int32_t> visible_points;  // (K) points seen before resampling
  // Object j's resampled cloud is rows [j * P, (j + 1) * P) (P = points per object).
  MatT<float> xyz;                                                      // (K * P, 3) table frame
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> rgb;  // (K * P, 3)

  int num_objects() const { return static_cast<int>(instance_ids.size()); }
};

struct Problem {
  std::int64_t index = 0;  // generator index: its randomness is Rng(seed).split(index)
  SceneSpec scene;         // shapes rebuilt from (family, params, colour) when read back
  std::vector<ExpertStep> steps;
  bool success = false;  // the expert reached every goal; training uses only these
  // [0] initial, [1] target, [2 + k] after expert step k.
  std::vector<Observation> observations;
};

}  // namespace nerp::sim
