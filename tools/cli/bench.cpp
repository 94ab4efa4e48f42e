// nerp bench <what>: benchmarks that print what they measured next to the machine's GEMM peak.
#include <cstdio>

#include "subcommands.h"
#include "train/train_step_bench.h"

namespace nerp::cli {

void register_bench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (speed and memory targets)");
  bench->require_subcommand(1);

  auto opts = std::make_shared<train::TrainStepBenchOptions>();
  CLI::App* ts = bench->add_subcommand(
      "train-step",
      "One joint training step of the NeRP core model (forward, backward, Adagrad) on synthetic "
      "graphs; prints median ms/step, graphs/s, achieved GFLOP/s vs this machine's GEMM peak "
      "measured in the same run, and peak memory");
  ts->add_option("--batch", opts->batch, "Graphs per step")->capture_default_str();
  ts->add_option("--objects", opts->objects, "Objects per graph")->capture_default_str();
  ts->add_option("--threads", opts->threads, "Threads (0 = all cores)")->capture_default_str();
  ts->add_option("--steps", opts->steps, "Timed steps")->capture_default_str();
  ts->add_option("--warmup", opts->warmup, "Untimed warm-up steps")->capture_default_str();
  ts->add_option("--seed", opts->seed, "Seed of the synthetic data and init")
      ->capture_default_str();
  ts->callback([opts] {
    const auto r = train::bench_train_step(*opts);
    std::fputs(train::format_report(*opts, r).c_str(), stdout);
  });
}

}  // namespace nerp::cli
