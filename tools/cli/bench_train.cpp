// nerp bench train: training speed on real dataset samples vs the synthetic train-step bench.
#include <cstdio>

#include "subcommands.h"
#include "train/train_bench.h"

namespace nerp::cli {

void register_bench_train(CLI::App& bench) {
  struct Args {
    train::TrainBenchOptions opts;
    std::string alignment = "oracle";
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "train",
      "Training speed on a dataset's samples through the trainer's data path (collate, joint "
      "loss, backward, Adagrad): median ms/step and graphs/s next to the synthetic train-step "
      "bench at the same batch and object count measured in the same run, the estimated time "
      "of one epoch, sample-loading time, peak memory and this machine's GEMM peak");
  c->add_option("--data", a->opts.data, "Dataset folder written by nerp datagen")->required();
  c->add_option("--batch", a->opts.batch, "Graphs per step")->capture_default_str();
  c->add_option("--steps", a->opts.steps, "Timed steps (each bench)")->capture_default_str();
  c->add_option("--warmup", a->opts.warmup, "Untimed warm-up steps")->capture_default_str();
  c->add_option("--threads", a->opts.threads, "Threads (0 = all cores)")->capture_default_str();
  c->add_option("--problems", a->opts.problems, "Load the first N problems (0 = all)")
      ->capture_default_str();
  c->add_option("--alignment", a->alignment, "How samples pair objects: oracle or features")
      ->capture_default_str()
      ->check(CLI::IsMember({"oracle", "features"}));
  c->add_option("--seed", a->opts.seed, "Seed of the init, dropout and batch order")
      ->capture_default_str();
  c->add_flag("--quiet", a->quiet, "No progress bar");
  c->callback([a] {
    a->opts.samples.alignment = train::parse_sample_alignment(a->alignment, "--alignment");
    a->opts.show_progress = !a->quiet;
    const auto r = train::bench_train(a->opts);
    std::fputs(train::format_report(a->opts, r).c_str(), stdout);
  });
}

}  // namespace nerp::cli
