#include "train/collision_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "autograd/variable.h"
#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "core/runtime.h"
#include "core/stats.h"

namespace nerp::train {
namespace {

using Clock = std::chrono::steady_clock;

// Points on the surface of a box of half sizes h centred at c: a stand-in observed cloud.
MatT<float> box_cloud(int points, const Eigen::Vector3f& c, const Eigen::Vector3f& h, Rng& rng) {
  MatT<float> out(points, 3);  // (P, 3)
  for (int i = 0; i < points; ++i) {
    Eigen::Vector3f p(rng.uniformf() * 2 - 1, rng.uniformf() * 2 - 1, rng.uniformf() * 2 - 1);
    const int axis = static_cast<int>(rng.below(3));
    p[axis] = rng.bernoulli(0.5) ? 1.0f : -1.0f;
    out.row(i) = (c + p.cwiseProduct(h)).transpose();
  }
  return out;
}

}  // namespace

std::vector<CollisionBenchRow> bench_collision_forward(const CollisionBenchOptions& o) {
  NERP_CHECK(o.batch >= 1 && o.reps >= 1 && o.warmup >= 0 && o.cloud_points >= 1,
             "bench collision: --batch, --reps and --points-per-cloud must be >= 1");
  NERP_CHECK(!o.num_points.empty(), "bench collision: --num-points needs at least one value");
  configure_runtime(o.threads);
  Rng rng(o.seed);
  Rng init = rng.split("init");
  const nn::CollisionNetConfig net_config = o.model;
  nn::CollisionNet<float> net(net_config, init);
  net.eval();
  // The planner's case: a moved object's cloud translated next to each other object.
  std::vector<MatT<float>> moved, other;
  Rng clouds = rng.split("clouds");
  for (int b = 0; b < o.batch; ++b) {
    const Eigen::Vector3f h(0.03f + 0.03f * clouds.uniformf(), 0.03f + 0.03f * clouds.uniformf(),
                            0.04f + 0.04f * clouds.uniformf());
    other.push_back(box_cloud(o.cloud_points, Eigen::Vector3f(0, 0, h.z()), h, clouds));
    const Eigen::Vector3f at(0.15f * (clouds.uniformf() - 0.5f), 0.15f * (clouds.uniformf() - 0.5f),
                             h.z());
    moved.push_back(box_cloud(o.cloud_points, at, h, clouds));
  }
  std::vector<CollisionBenchRow> rows;
  for (int points : o.num_points) {
    NERP_CHECK(points >= 1,
               "bench collision: --num-points must be >= 1, got " + std::to_string(points));
    CollisionBenchRow row;
    row.num_points = points;
    std::vector<double> input_ms, forward_ms;
    Rng sub = rng.split("subsample").split(static_cast<std::uint64_t>(points));
    for (int r = 0; r < o.warmup + o.reps; ++r) {
      const auto t0 = Clock::now();
      std::vector<nn::PointCloud<float>> inputs;
      for (int b = 0; b < o.batch; ++b)
        inputs.push_back(
            nn::collision_input<float>(moved[b], other[b], points, sub, net_config.gap_feature));
      const auto batch = nn::PointCloudBatch<float>::build(inputs);
      const auto t1 = Clock::now();
      ag::NoGradGuard no_grad;
      const ag::Var<float> logits = net.forward(batch);  // (B, 1)
      const auto t2 = Clock::now();
      row.graph_free = logits.node()->inputs.empty() && !logits.node()->backward_fn;
      if (r < o.warmup) continue;
      input_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      forward_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    row.input_ms = median(input_ms);
    row.forward_ms = median(forward_ms);
    row.pairs_per_s = o.batch / (row.forward_ms / 1000);
    row.pairs_per_s_total = o.batch / ((row.input_ms + row.forward_ms) / 1000);
    rows.push_back(row);
  }
  return rows;
}

std::string format_collision_bench(const CollisionBenchOptions& o,
                                   const std::vector<CollisionBenchRow>& rows) {
  char buf[256];
  std::string out = version_string() + ": collision net u_xi, no-grad forward, batch " +
                    std::to_string(o.batch) + " pairs, " + std::to_string(runtime_threads()) +
                    " thread(s), clouds of " + std::to_string(o.cloud_points) + " points, " +
                    std::to_string(o.reps) + " timed batches (medians)\n";
  out += "num_points  inputs ms  forward ms  pairs/s (forward)  pairs/s (inputs+forward)  graph\n";
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "%10d  %9.2f  %10.2f  %17.0f  %24.0f  %s\n", r.num_points,
                  r.input_ms, r.forward_ms, r.pairs_per_s, r.pairs_per_s_total,
                  r.graph_free ? "none" : "RECORDED");
    out += buf;
  }
  return out;
}

}  // namespace nerp::train
