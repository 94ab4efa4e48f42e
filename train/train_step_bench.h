#pragma once
// `nerp bench train-step`: one joint training step of the NeRP core model (forward, backward,
// Adagrad) on synthetic graphs, compared with this machine's own GEMM peak measured in the run.
#include <cstdint>
#include <string>

namespace nerp::train {

struct TrainStepBenchOptions {
  int batch = 64;   // graphs per step
  int objects = 5;  // objects per graph
  int threads = 0;  // 0 = all cores
  int steps = 20;   // timed steps (after warm-up)
  int warmup = 3;
  std::uint64_t seed = 0;
};

struct TrainStepBenchResult {
  double median_ms = 0, min_ms = 0, max_ms = 0;
  double graphs_per_s = 0;
  double gflop_per_step = 0;
  double achieved_gflops = 0;   // at the median step time
  double gemm_peak_gflops = 0;  // core/gemm_bench.h measure_gemm_peak, same thread count
  std::string gemm_peak;        // its description (kernel, shape)
  std::int64_t peak_rss = 0;
  std::int64_t parameters = 0;
  int threads = 0;
};

TrainStepBenchResult bench_train_step(const TrainStepBenchOptions& opts);
// The human-readable report printed by the command.
std::string format_report(const TrainStepBenchOptions& opts, const TrainStepBenchResult& r);

}  // namespace nerp::train
