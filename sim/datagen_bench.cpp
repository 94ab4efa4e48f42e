#include "sim/datagen_bench.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/error.h"
#include "sim/datagen_run.h"
#include "sim/problem_generator.h"

namespace nerp::sim {
namespace fs = std::filesystem;
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Centroid of each object's points; ids ascending.
std::vector<std::pair<int, Eigen::Vector3d>> centroids(const PointCloud& c) {
  std::vector<std::pair<int, Eigen::Vector3d>> out;
  std::vector<int> count;
  for (Eigen::Index i = 0; i < c.points.rows(); ++i) {
    const int id = c.ids(i);
    if (id < 1) continue;
    if (static_cast<int>(out.size()) < id) {
      out.resize(static_cast<std::size_t>(id), {0, Eigen::Vector3d::Zero()});
      count.resize(static_cast<std::size_t>(id), 0);
    }
    out[static_cast<std::size_t>(id - 1)].first = id;
    out[static_cast<std::size_t>(id - 1)].second += c.points.row(i).transpose().cast<double>();
    ++count[static_cast<std::size_t>(id - 1)];
  }
  for (std::size_t k = 0; k < out.size(); ++k)
    if (count[k] > 0) out[k].second /= count[k];
  return out;
}

}  // namespace

DatagenBenchResult bench_datagen(const DatagenParams& params, const DatagenBenchOptions& o) {
  NERP_CHECK(o.problems >= 1 && o.jobs >= 1 && o.views >= 1 && o.accuracy_scenes >= 1,
             "bench datagen: --problems, --jobs, --views, --accuracy-scenes: expected >= 1");
  DatagenBenchResult r;
  r.width = params.camera.width;
  r.height = params.camera.height;
  r.full_width = params.full_camera.width;
  r.full_height = params.full_camera.height;

  // Scenes for the render timings and the accuracy comparison.
  SceneSampler sampler(params.scene);
  std::vector<SceneSpec> scenes;
  for (std::uint64_t k = 0; static_cast<int>(scenes.size()) < o.accuracy_scenes && k < 1000; ++k) {
    Rng rng = Rng(params.seed).split("bench").split(k);
    if (auto s = sampler.sample(rng)) scenes.push_back(std::move(*s));
  }
  NERP_CHECK(!scenes.empty(), "bench datagen: the sampler made no scene");
  Rng pose_rng = Rng(params.seed).split("bench-camera");
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    poses.push_back(RayCastCamera::sample_pose(params.camera_poses, pose_rng));

  auto time_views = [&](const CameraIntrinsics& cam) {
    const double t0 = now_s();
    for (int v = 0; v < o.views; ++v) {
      const std::size_t k = static_cast<std::size_t>(v) % scenes.size();
      const World w = build_world(scenes[k], scenes[k].initial);
      const RayCastCamera c(cam, poses[k]);
      Rng noise = Rng(1).split(static_cast<std::uint64_t>(v));
      (void)c.render(w, params.render, &noise);
    }
    return o.views / (now_s() - t0);
  };
  r.views_per_s = time_views(params.camera);
  r.rays_per_s = r.views_per_s * params.camera.width * params.camera.height;
  r.full_views_per_s = time_views(params.full_camera);

  // Accuracy: noise-free views of the same scenes at both resolutions.
  double sum_res = 0, sum_sample = 0;
  int n_res = 0, n_sample = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const World w = build_world(scenes[k], scenes[k].initial);
    const RgbdFrame lo = RayCastCamera(params.camera, poses[k]).render(w);
    const RgbdFrame hi = RayCastCamera(params.full_camera, poses[k]).render(w);
    const auto c_lo = centroids(frame_to_cloud(lo, false)),
               c_hi = centroids(frame_to_cloud(hi, false));
    for (std::size_t j = 0; j < std::min(c_lo.size(), c_hi.size()); ++j) {
      if (c_lo[j].first == 0 || c_hi[j].first == 0) continue;
      const double d = (c_lo[j].second - c_hi[j].second).norm() * 1e3;
      sum_res += d;
      r.max_centroid_shift_resolution_mm = std::max(r.max_centroid_shift_resolution_mm, d);
      ++n_res;
    }
    Rng rng = Rng(params.seed).split("bench-resample").split(k);
    const Observation obs = observe(lo, params.points_per_object, rng);
    for (int j = 0; j < obs.num_objects(); ++j) {
      const int id = obs.instance_ids[static_cast<std::size_t>(j)];
      if (id > static_cast<int>(c_lo.size()) || c_lo[static_cast<std::size_t>(id - 1)].first == 0)
        continue;
      const Eigen::Vector3d m =
          obs.xyz
              .middleRows(static_cast<Eigen::Index>(j) * params.points_per_object,
                          params.points_per_object)
              .colwise()
              .mean()
              .transpose()
              .cast<double>();
      sum_sample += (m - c_lo[static_cast<std::size_t>(id - 1)].second).norm() * 1e3;
      ++n_sample;
    }
  }
  r.centroid_shift_resolution_mm = n_res ? sum_res / n_res : 0;
  r.centroid_shift_resample_mm = n_sample ? sum_sample / n_sample : 0;

  // End to end with J workers, into a temporary folder.
  DatagenParams p = params;
  p.problems = o.problems;
  p.problems_per_shard = std::max(1, o.problems / (2 * o.jobs));
  const fs::path dir = fs::temp_directory_path() /
                       ("nerp-bench-datagen-" + std::to_string(static_cast<long long>(getpid())));
  fs::remove_all(dir);
  DatagenRunOptions ro;
  ro.out_dir = dir.string();
  ro.jobs = o.jobs;
  ro.config_dump = "bench";
  ro.progress_bar = false;
  DatagenReport rep;
  try {
    rep = run_datagen(p, ro);
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
  fs::remove_all(dir);
  r.problems_per_s = rep.problems_attempted / rep.seconds;
  r.seconds_per_problem_per_worker = rep.seconds * o.jobs / rep.problems_attempted;
  r.projected_s = params.problems / r.problems_per_s;
  r.views_per_problem =
      static_cast<double>(rep.views_rendered) / std::max<std::int64_t>(1, rep.manifest.written());
  std::int64_t bytes = 0;
  for (const ShardEntry& e : rep.manifest.shards) bytes += e.bytes;
  r.bytes_per_problem =
      static_cast<double>(bytes) / std::max<std::int64_t>(1, rep.manifest.written());
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  r.peak_rss_mib = ru.ru_maxrss / 1024.0;
  return r;
}

std::string format_report(const DatagenParams& p, const DatagenBenchOptions& o,
                          const DatagenBenchResult& r) {
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "datagen benchmark (%d objects, %d points per object, %u hardware threads)\n"
      "  render, 1 thread, %dx%d:   %.1f views/s, %.2f M rays/s (%.0f ns/ray)\n"
      "  render, 1 thread, %dx%d:   %.1f views/s (full resolution)\n"
      "  end to end, %d jobs:       %.2f problems/s over %d problems (%.0f ms per problem per "
      "worker, %.1f views per problem)\n"
      "  projected %lld problems:  %.1f min\n"
      "  shard size:               %.1f KiB per problem (%.0f MiB per 1000)\n"
      "  peak memory (this run):   %.0f MiB\n"
      "  resolution cost:          object centroid %dx%d vs %dx%d: mean %.2f mm, max %.2f mm\n"
      "  resampling cost:          centroid of %d resampled points vs all visible: mean %.2f mm\n",
      p.scene.num_objects, p.points_per_object, std::thread::hardware_concurrency(), r.width,
      r.height, r.views_per_s, r.rays_per_s / 1e6, 1e9 / r.rays_per_s, r.full_width, r.full_height,
      r.full_views_per_s, o.jobs, r.problems_per_s, o.problems,
      r.seconds_per_problem_per_worker * 1e3, r.views_per_problem,
      static_cast<long long>(p.problems), r.projected_s / 60, r.bytes_per_problem / 1024,
      r.bytes_per_problem * 1000 / (1024 * 1024), r.peak_rss_mib, r.width, r.height, r.full_width,
      r.full_height, r.centroid_shift_resolution_mm, r.max_centroid_shift_resolution_mm,
      p.points_per_object, r.centroid_shift_resample_mm);
  return buf;
}

}  // namespace nerp::sim
