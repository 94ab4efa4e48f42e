#pragma once
// `nerp bench train`: training speed on real dataset samples, through the trainer's data path
// (shuffled batches, collate, joint loss, backward, Adagrad), next to the synthetic step of
// `bench train-step` (the same synthetic graphs) at the same batch and object count, so the
// report says whether the data path costs anything the model step does not.
//
// The two are timed interleaved, one dataset step then one synthetic step on a twin model
// (same init), so that load from other processes on a shared machine hits both alike; the
// ratio is the median of the per-pair ratios.
#include <cstdint>
#include <string>

#include "train/dataset_samples.h"
#include "train/train_step_bench.h"

namespace nerp::train {

struct TrainBenchOptions {
  std::string data;  // dataset folder (nerp datagen)
  int batch = 64;    // graphs per step
  int steps = 20;    // timed steps (after warm-up), for each of the two benches
  int warmup = 3;
  int threads = 0;            // 0 = all cores
  std::int64_t problems = 0;  // the first N problems are loaded; 0 = all
  SampleOptions samples;      // oracle or feature alignment (data.alignment)
  std::uint64_t seed = 0;     // model init, dropout and batch order
  bool show_progress = true;

  void validate() const;  // throws nerp::Error naming the option
};

struct TrainBenchResult {
  std::int64_t dataset_problems = 0;  // stored in the dataset
  std::int64_t problems = 0;          // loaded
  SampleStats stats;
  double mean_nodes = 0;  // per sample
  int objects = 0;        // the dataset's objects per scene (the synthetic bench's graph size)
  double load_s = 0;      // reading the problems and making their samples
  double median_ms = 0, min_ms = 0, max_ms = 0;  // whole step, collate included
  double collate_ms = 0;                         // median
  double graphs_per_s = 0;                       // at the median
  double epoch_s = 0;           // estimated: one pass over every sample of the whole dataset
  double synthetic_ms = 0;      // median synthetic step, same batch and threads
  int synthetic_objects = 0;    // its graph size: the dataset's objects per scene
  double pair_ratio = 0;        // median over pairs of dataset step / synthetic step
  double synthetic_gflops = 0;  // GEMM work of the synthetic step at its median time
  double gemm_peak_gflops = 0;  // core/gemm_bench.h measure_gemm_peak, same threads
  std::string gemm_peak;        // its description (kernel, shape)
  std::int64_t peak_rss = 0;    // bytes, the whole run (samples, model, both benches)
  int threads = 0;
};

// throws: nerp::Error from the options, the reader (naming the file), or when the loaded
//         problems give fewer samples than one batch.
TrainBenchResult bench_train(const TrainBenchOptions& opts);
// The human-readable report printed by the command.
std::string format_report(const TrainBenchOptions& opts, const TrainBenchResult& r);

}  // namespace nerp::train
