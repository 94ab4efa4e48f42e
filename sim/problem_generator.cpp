#include "sim/problem_generator.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"

namespace nerp::sim {

std::vector<int> resample_indices(int points, int count, Rng& rng) {
  NERP_CHECK(points >= 1 && count >= 1, "resample_indices: expected points >= 1 and count >= 1");
  std::vector<int> idx(static_cast<std::size_t>(std::max(points, count)));
  if (points >= count) {
    // Partial Fisher-Yates: the first `count` entries are a uniform sample without replacement.
    std::iota(idx.begin(), idx.begin() + points, 0);
    for (int i = 0; i < count; ++i)
      std::swap(idx[static_cast<std::size_t>(i)],
                idx[static_cast<std::size_t>(
                    i + static_cast<int>(rng.below(static_cast<std::uint64_t>(points - i))))]);
  } else {
    std::iota(idx.begin(), idx.begin() + points, 0);
    for (int i = points; i < count; ++i)
      idx[static_cast<std::size_t>(i)] =
          static_cast<int>(rng.below(static_cast<std::uint64_t>(points)));
  }
  idx.resize(static_cast<std::size_t>(count));
  return idx;
}

Observation observe(const RgbdFrame& frame, int points_per_object, Rng& rng) {
  const PointCloud cloud = frame_to_cloud(frame, /*include_table=*/false);
  Observation obs;
  obs.camera_pose = frame.camera_pose;
  // Oracle segmentation: group the rows by instance id (a counting pass, then one index list per
  // object in row order, so the result does not depend on any hashing).
  std::vector<std::int32_t> ids(cloud.ids.data(), cloud.ids.data() + cloud.ids.size());
  std::vector<std::int32_t> unique = ids;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  unique.erase(std::remove_if(unique.begin(), unique.end(), [](int id) { return id < 1; }),
               unique.end());
  const int k = static_cast<int>(unique.size()), p = points_per_object;
  std::vector<std::vector<int>> rows(unique.size());
  for (int i = 0; i < static_cast<int>(ids.size()); ++i) {
    const auto it =
        std::lower_bound(unique.begin(), unique.end(), ids[static_cast<std::size_t>(i)]);
    if (it != unique.end() && *it == ids[static_cast<std::size_t>(i)])
      rows[static_cast<std::size_t>(it - unique.begin())].push_back(i);
  }
  obs.instance_ids = unique;
  obs.xyz.resize(static_cast<Eigen::Index>(k) * p, 3);
  obs.rgb.resize(static_cast<Eigen::Index>(k) * p, 3);
  for (int j = 0; j < k; ++j) {
    const std::vector<int>& r = rows[static_cast<std::size_t>(j)];
    obs.visible_points.push_back(static_cast<std::int32_t>(r.size()));
    const std::vector<int> pick = resample_indices(static_cast<int>(r.size()), p, rng);
    for (int q = 0; q < p; ++q) {
      const int src = r[static_cast<std::size_t>(pick[static_cast<std::size_t>(q)])];
      obs.xyz.row(static_cast<Eigen::Index>(j) * p + q) = cloud.points.row(src);
      obs.rgb.row(static_cast<Eigen::Index>(j) * p + q) = cloud.rgb.row(src);
    }
  }
  return obs;
}

ProblemGenerator::ProblemGenerator(const DatagenParams& params)
    : params_(params), sampler_(params.scene) {
  params_.camera.validate();
}

Observation ProblemGenerator::view(const World& world, const Eigen::Isometry3d& pose, Rng& rng,
                                   Rng& noise_rng) {
  const RayCastCamera cam(params_.camera, pose);
  const RgbdFrame frame = cam.render(world, params_.render, &noise_rng);
  ++views_;
  rays_ += static_cast<std::int64_t>(frame.width) * frame.height;
  return observe(frame, params_.points_per_object, rng);
}

std::optional<Problem> ProblemGenerator::generate(std::int64_t index) {
  NERP_CHECK(index >= 0, "ProblemGenerator::generate: index: expected >= 0");
  const Rng root = Rng(params_.seed).split(static_cast<std::uint64_t>(index));
  Rng scene_rng = root.split("scene"), expert_rng = root.split("expert");
  Rng camera_rng = root.split("camera"), sample_rng = root.split("resample");
  Rng noise_rng = root.split("noise");
  std::optional<SceneSpec> scene = sampler_.sample(scene_rng);
  if (!scene) return std::nullopt;

  Problem pr;
  pr.index = index;
  pr.scene = std::move(*scene);
  ExpertResult solved = solve_with_expert(pr.scene, expert_rng, params_.expert);
  pr.steps = std::move(solved.steps);
  pr.success = solved.success;

  const Eigen::Isometry3d fixed_pose = RayCastCamera::sample_pose(params_.camera_poses, camera_rng);
  auto pose = [&] {
    return params_.new_pose_per_observation
               ? RayCastCamera::sample_pose(params_.camera_poses, camera_rng)
               : fixed_pose;
  };
  World world = build_world(pr.scene, pr.scene.initial);  // object k has id k + 1
  pr.observations.push_back(view(world, pose(), sample_rng, noise_rng));
  pr.observations.back().kind = Observation::Kind::kInitial;
  {
    const World target = build_world(pr.scene, pr.scene.target);
    pr.observations.push_back(view(target, pose(), sample_rng, noise_rng));
    pr.observations.back().kind = Observation::Kind::kTarget;
  }
  for (std::size_t s = 0; s < pr.steps.size(); ++s) {
    world.set_pose(pr.steps[s].object + 1, pr.steps[s].to);
    pr.observations.push_back(view(world, pose(), sample_rng, noise_rng));
    pr.observations.back().kind = Observation::Kind::kAfterStep;
    pr.observations.back().step = static_cast<int>(s);
  }
  return pr;
}

}  // namespace nerp::sim
