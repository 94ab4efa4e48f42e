#pragma once
// Makes one dataset problem: samples the scene, solves it with the expert, and observes it with
// the ray-cast camera (initial view, target view, a view after every expert step), segmenting
// each view by the renderer's instance mask (oracle segmentation, as graph::segment_oracle) and
// resampling every object cloud to a fixed number of points.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "sim/camera.h"
#include "sim/datagen_params.h"
#include "sim/dataset_problem.h"
#include "sim/scene_sampler.h"

namespace nerp::sim {

// Indices of `points` rows to keep: `count` distinct ones drawn at random when points >= count,
// else every row once followed by random repeats.
//   requires: points >= 1, count >= 1.   ensures: size() == count, every index in [0, points).
std::vector<int> resample_indices(int points, int count, Rng& rng);

// Segments a rendered view by instance id (ids >= 1) and resamples each object to
// points_per_object points.
//   ensures: instance_ids ascending; xyz and rgb are (K * points_per_object, 3).
Observation observe(const RgbdFrame& frame, int points_per_object, Rng& rng);

class ProblemGenerator {
 public:
  // requires: params valid (DatagenParams::from_config ensures it).
  explicit ProblemGenerator(const DatagenParams& params);

  // Problem `index`, whose randomness comes only from Rng(params.seed).split(index) (so it does
  // not depend on which worker makes it or what it made before), or nullopt when the sampler
  // cannot make the scene within its attempt limits. The expert's failures are returned with
  // success = false.
  std::optional<Problem> generate(std::int64_t index);

  std::int64_t views_rendered() const { return views_; }
  std::int64_t rays_cast() const { return rays_; }

 private:
  Observation view(const World& world, const Eigen::Isometry3d& pose, Rng& rng, Rng& noise_rng);

  DatagenParams params_;
  SceneSampler sampler_;
  std::int64_t views_ = 0, rays_ = 0;
};

}  // namespace nerp::sim
