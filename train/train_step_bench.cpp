#include "train/train_step_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "autograd/ops.h"
#include "core/error.h"
#include "core/gemm_bench.h"
#include "core/runtime.h"
#include "core/stats.h"
#include "nn/adagrad.h"
#include "nn/nerp_model.h"

namespace nerp::train {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

TrainStepBenchResult bench_train_step(const TrainStepBenchOptions& o) {
  NERP_CHECK(o.batch >= 1 && o.batch <= 4096,
             "--batch must be in [1, 4096], got " + std::to_string(o.batch));
  NERP_CHECK(o.objects >= 1 && o.objects <= nn::GraphBatch::kMaxObjects,
             "--objects must be in [1, " + std::to_string(nn::GraphBatch::kMaxObjects) + "], got " +
                 std::to_string(o.objects));
  NERP_CHECK(o.steps >= 1, "--steps must be >= 1, got " + std::to_string(o.steps));
  NERP_CHECK(o.threads >= 0, "--threads must be >= 0, got " + std::to_string(o.threads));
  configure_runtime(o.threads);

  TrainStepBenchResult r;
  r.threads = runtime_threads();
  const GemmPeak peak = measure_gemm_peak();
  r.gemm_peak_gflops = peak.gflops;
  r.gemm_peak = peak.describe();

  Rng rng(o.seed);
  Rng init = rng.split("init"), data = rng.split("data"), drop = rng.split("dropout");
  nn::NerpModel<float> model(nn::NerpNetConfig{}, init);
  model.train();
  r.parameters = model.num_parameters();
  nn::Adagrad<float> optim(model.named_parameters());

  // Synthetic graphs: centroids on a 1 m x 1 m table, now and in the target.
  const nn::GraphBatch batch = nn::GraphBatch::build(std::vector<int>(o.batch, o.objects));
  Mat x(batch.num_nodes(), 6);
  for (Index i = 0; i < x.rows(); ++i)
    for (int c = 0; c < 6; ++c)
      x(i, c) = static_cast<float>(c % 3 == 2 ? data.uniform(0.0, 0.1) : data.uniform(-0.5, 0.5));
  nn::NerpTargets<float> targets;
  targets.delta.resize(o.batch, 3);
  targets.goal.resize(o.batch, 1);
  for (int g = 0; g < o.batch; ++g) {
    targets.selected.push_back(static_cast<std::int32_t>(data.below(o.objects)));
    for (int c = 0; c < 3; ++c) targets.delta(g, c) = static_cast<float>(data.uniform(-0.3, 0.3));
    targets.goal(g, 0) = data.bernoulli(0.5) ? 1.0f : 0.0f;
  }
  const ag::Var<float> xv(x);

  std::vector<double> times;
  std::int64_t flops = 0;
  for (int s = 0; s < o.warmup + o.steps; ++s) {
    ag::reset_gemm_flops();
    const auto t0 = Clock::now();
    optim.zero_grad();
    nn::NerpLoss<float> loss = model.loss(batch, xv, targets, drop);
    loss.total.backward();
    optim.step();
    const double ms = ms_since(t0);
    flops = ag::gemm_flops();
    if (s >= o.warmup) times.push_back(ms);
  }
  r.median_ms = median(times);
  r.min_ms = *std::min_element(times.begin(), times.end());
  r.max_ms = *std::max_element(times.begin(), times.end());
  r.graphs_per_s = o.batch / (r.median_ms / 1000.0);
  r.gflop_per_step = static_cast<double>(flops) / 1e9;
  r.achieved_gflops = r.gflop_per_step / (r.median_ms / 1000.0);
  r.peak_rss = peak_rss_bytes();
  return r;
}

std::string format_report(const TrainStepBenchOptions& o, const TrainStepBenchResult& r) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "train-step: batch %d graphs x %d objects, %lld parameters, %d thread(s), "
                "%d timed steps after %d warm-up\n"
                "  step time      median %.1f ms (min %.1f, max %.1f)\n"
                "  throughput     %.0f graphs/s\n"
                "  GEMM work      %.2f GFLOP/step -> %.1f GFLOP/s achieved\n"
                "  GEMM peak      %s\n"
                "  ratio          %.2f of peak\n"
                "  peak memory    %.0f MiB (VmHWM)\n",
                o.batch, o.objects, static_cast<long long>(r.parameters), r.threads, o.steps,
                o.warmup, r.median_ms, r.min_ms, r.max_ms, r.graphs_per_s, r.gflop_per_step,
                r.achieved_gflops, r.gemm_peak.c_str(), r.achieved_gflops / r.gemm_peak_gflops,
                r.peak_rss / 1048576.0);
  return buf;
}

}  // namespace nerp::train
