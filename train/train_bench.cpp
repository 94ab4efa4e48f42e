#include "train/train_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "autograd/ops.h"
#include "core/error.h"
#include "core/gemm_bench.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/runtime.h"
#include "core/stats.h"
#include "nn/adagrad.h"
#include "nn/nerp_model.h"
#include "sim/dataset_reader.h"
#include "train/collate.h"

namespace nerp::train {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The synthetic graphs of `bench train-step` (train_step_bench.cpp): centroids on a 1 m x 1 m
// table now and in the target, random expert picks, translations and goal labels.
struct SyntheticBatch {
  nn::GraphBatch graphs;
  Mat x;  // (batch * objects, 6)
  nn::NerpTargets<float> targets;
};

SyntheticBatch synthetic_batch(int batch, int objects, Rng data) {
  SyntheticBatch b;
  b.graphs = nn::GraphBatch::build(std::vector<int>(static_cast<std::size_t>(batch), objects));
  b.x.resize(b.graphs.num_nodes(), 6);
  for (Index i = 0; i < b.x.rows(); ++i)
    for (int c = 0; c < 6; ++c)
      b.x(i, c) = static_cast<float>(c % 3 == 2 ? data.uniform(0.0, 0.1) : data.uniform(-0.5, 0.5));
  b.targets.delta.resize(batch, 3);
  b.targets.goal.resize(batch, 1);
  for (int g = 0; g < batch; ++g) {
    b.targets.selected.push_back(static_cast<std::int32_t>(data.below(objects)));
    for (int c = 0; c < 3; ++c) b.targets.delta(g, c) = static_cast<float>(data.uniform(-0.3, 0.3));
    b.targets.goal(g, 0) = data.bernoulli(0.5) ? 1.0f : 0.0f;
  }
  return b;
}

}  // namespace

void TrainBenchOptions::validate() const {
  NERP_CHECK(!data.empty(), "--data: expected a dataset folder");
  NERP_CHECK(batch >= 1 && batch <= 4096,
             "--batch must be in [1, 4096], got " + std::to_string(batch));
  NERP_CHECK(steps >= 1, "--steps must be >= 1, got " + std::to_string(steps));
  NERP_CHECK(warmup >= 0, "--warmup must be >= 0, got " + std::to_string(warmup));
  NERP_CHECK(threads >= 0, "--threads must be >= 0, got " + std::to_string(threads));
  NERP_CHECK(problems >= 0, "--problems must be >= 0 (0 = all), got " + std::to_string(problems));
  samples.features.validate();
}

TrainBenchResult bench_train(const TrainBenchOptions& o) {
  o.validate();
  configure_runtime(o.threads);
  TrainBenchResult r;
  r.threads = runtime_threads();

  // Samples as `nerp train` makes them (failed problems skipped from their summary).
  const auto t_load = Clock::now();
  sim::DatasetReader reader(o.data);
  r.dataset_problems = reader.size();
  r.objects = reader.manifest().num_objects;
  r.problems = o.problems == 0 ? reader.size() : std::min(o.problems, reader.size());
  std::vector<CoreSample> samples;
  {
    ProgressBar bar("samples", r.problems);
    const bool was_quiet = ProgressBar::quiet();
    if (!o.show_progress) ProgressBar::set_quiet(true);
    for (std::int64_t i = 0; i < r.problems; ++i) {
      if (!reader.summary(i).success) {
        r.stats.problems += 1;
        r.stats.failed_problems += 1;
      } else {
        append_samples(reader.load(i), samples, r.stats, o.samples);
      }
      bar.tick();
    }
    bar.finish();
    ProgressBar::set_quiet(was_quiet);
  }
  r.load_s = std::chrono::duration<double>(Clock::now() - t_load).count();
  NERP_CHECK(static_cast<int>(samples.size()) >= o.batch,
             o.data + ": " + std::to_string(r.problems) + " problems gave " +
                 std::to_string(samples.size()) + " samples, fewer than one batch of " +
                 std::to_string(o.batch));
  double nodes = 0;
  for (const auto& s : samples) nodes += static_cast<double>(s.nodes.rows());
  r.mean_nodes = nodes / static_cast<double>(samples.size());

  // The trainer's step (core_trainer.cpp) on batches of a shuffled order, and the synthetic
  // step on a twin model, interleaved.
  const Rng root(o.seed);
  Rng init_d = root.split("init"), init_s = root.split("init");
  Rng dropout = root.split("dropout");
  nn::NerpModel<float> model(nn::NerpNetConfig{}, init_d), twin(nn::NerpNetConfig{}, init_s);
  model.train();
  twin.train();
  nn::Adagrad<float> optim(model.named_parameters()), twin_optim(twin.named_parameters());
  r.synthetic_objects = std::clamp(r.objects, 1, nn::GraphBatch::kMaxObjects);
  const SyntheticBatch syn = synthetic_batch(o.batch, r.synthetic_objects, root.split("data"));
  const ag::Var<float> syn_x(syn.x);

  std::vector<std::int32_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::int32_t>(i);
  Rng shuffle = root.split("shuffle");
  shuffle.shuffle(order);
  std::vector<double> step_ms, collate_ms, syn_ms, ratios;
  std::int64_t syn_flops = 0;
  std::size_t pos = 0;
  for (int s = 0; s < o.warmup + o.steps; ++s) {
    if (pos + static_cast<std::size_t>(o.batch) > order.size()) pos = 0;
    auto t0 = Clock::now();
    std::vector<const CoreSample*> part;
    for (int k = 0; k < o.batch; ++k) part.push_back(&samples[order[pos++]]);
    const CoreBatch b = collate(part);
    const double c_ms = ms_since(t0);
    optim.zero_grad();
    const auto loss = model.loss(b.graphs, ag::Var<float>(b.x), b.targets, dropout);
    loss.total.backward();
    optim.step();
    const double d_ms = ms_since(t0);

    ag::reset_gemm_flops();
    t0 = Clock::now();
    twin_optim.zero_grad();
    const auto syn_loss = twin.loss(syn.graphs, syn_x, syn.targets, dropout);
    syn_loss.total.backward();
    twin_optim.step();
    const double s_ms = ms_since(t0);
    syn_flops = ag::gemm_flops();
    if (s >= o.warmup) {
      step_ms.push_back(d_ms);
      collate_ms.push_back(c_ms);
      syn_ms.push_back(s_ms);
      ratios.push_back(d_ms / s_ms);
    }
  }
  r.median_ms = median(step_ms);
  r.min_ms = *std::min_element(step_ms.begin(), step_ms.end());
  r.max_ms = *std::max_element(step_ms.begin(), step_ms.end());
  r.collate_ms = median(collate_ms);
  r.synthetic_ms = median(syn_ms);
  r.pair_ratio = median(ratios);
  r.synthetic_gflops = static_cast<double>(syn_flops) / 1e9 / (r.synthetic_ms / 1000.0);
  r.graphs_per_s = o.batch / (r.median_ms / 1000.0);
  // Every sample of the whole dataset once (extrapolated from the loaded problems).
  const double all_samples = static_cast<double>(samples.size()) *
                             static_cast<double>(r.dataset_problems) /
                             static_cast<double>(std::max<std::int64_t>(1, r.problems));
  r.epoch_s = std::ceil(all_samples / o.batch) * r.median_ms / 1000.0;
  const GemmPeak peak = measure_gemm_peak();
  r.gemm_peak_gflops = peak.gflops;
  r.gemm_peak = peak.describe();
  r.peak_rss = peak_rss_bytes();
  return r;
}

std::string format_report(const TrainBenchOptions& o, const TrainBenchResult& r) {
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "train: %s, %lld of %lld problems loaded (%s alignment), %lld samples, %.2f nodes per "
      "sample; batch %d, %d thread(s), %d timed step pairs after %d warm-up\n"
      "  sample loading   %.1f s (%.2f ms per problem); steps skipped: moved object unseen "
      "%lld, unmatched %lld, mispaired %lld (mispaired nodes kept: %lld)\n"
      "  dataset step     median %.1f ms (min %.1f, max %.1f), collate %.2f ms\n"
      "  throughput       %.0f graphs/s\n"
      "  synthetic step   median %.1f ms (bench train-step graphs: %d objects, same batch and "
      "threads, interleaved)\n"
      "  dataset/synth.   %.2f median per pair (target <= 1.20: the data path is %s)\n"
      "  one epoch        %s (every sample of the %lld problems once, at the median step)\n"
      "  GEMM peak        %s; the synthetic step achieves %.1f GFLOP/s\n"
      "  peak memory      %.0f MiB (VmHWM; target < 4096)\n",
      o.data.c_str(), static_cast<long long>(r.problems),
      static_cast<long long>(r.dataset_problems), to_string(o.samples.alignment).c_str(),
      static_cast<long long>(r.stats.samples), r.mean_nodes, o.batch, r.threads, o.steps, o.warmup,
      r.load_s, 1000.0 * r.load_s / static_cast<double>(std::max<std::int64_t>(1, r.problems)),
      static_cast<long long>(r.stats.unseen_moved), static_cast<long long>(r.stats.unmatched_moved),
      static_cast<long long>(r.stats.mismatched_moved),
      static_cast<long long>(r.stats.mismatched_nodes), r.median_ms, r.min_ms, r.max_ms,
      r.collate_ms, r.graphs_per_s, r.synthetic_ms, r.synthetic_objects, r.pair_ratio,
      r.pair_ratio <= 1.2 ? "not the bottleneck" : "SLOWER than the model step",
      format_duration(r.epoch_s).c_str(), static_cast<long long>(r.dataset_problems),
      r.gemm_peak.c_str(), r.synthetic_gflops, r.peak_rss / 1048576.0);
  return buf;
}

}  // namespace nerp::train
