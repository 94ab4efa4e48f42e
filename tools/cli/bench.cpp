// nerp bench <what>: benchmarks that print what they measured next to the machine's GEMM peak.
#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/gemm_bench.h"
#include "core/runtime.h"
#include "subcommands.h"
#include "train/train_step_bench.h"

namespace nerp::cli {

namespace {

// Runs the PyTorch reference script and returns its step_ms (it prints "... step_ms=228.44 ...").
double run_torch_reference(const std::string& script, const train::TrainStepBenchOptions& o,
                           int threads) {
  NERP_CHECK(script.find('\'') == std::string::npos, "--torch: a path without quotes, please");
  const std::string t = std::to_string(threads);
  const std::string cmd = "OPENBLAS_NUM_THREADS=" + t + " OMP_NUM_THREADS=" + t +
                          " /usr/bin/python3 '" + script + "' --threads " + t + " --batch " +
                          std::to_string(o.batch) + " --objects " + std::to_string(o.objects) +
                          " 2>&1";
  std::FILE* pipe = popen(cmd.c_str(), "r");
  NERP_CHECK(pipe, "--torch: could not start /usr/bin/python3 for " + script);
  std::string output;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  const auto at = output.rfind("step_ms=");
  NERP_CHECK(status == 0 && at != std::string::npos,
             "--torch: " + script + " did not report step_ms= (exit status " +
                 std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                 "); its output ends with:\n" +
                 output.substr(output.size() > 2000 ? output.size() - 2000 : 0));
  return std::stod(output.substr(at + 8));
}

}  // namespace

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
  auto torch_script = std::make_shared<std::string>();
  ts->add_option(
        "--torch", *torch_script,
        "Also run this PyTorch reference of the same step with Debian's /usr/bin/python3 (e.g. "
        "../shared/bench/torch_nerp_step.py; python3-torch) after nerp's, with the "
        "same batch, objects and threads, and print how many times faster nerp is")
      ->check(CLI::ExistingFile);
  ts->callback([opts, torch_script] {
    const auto r = train::bench_train_step(*opts);
    std::fputs(train::format_report(*opts, r).c_str(), stdout);
    if (torch_script->empty()) return;
    const double torch_ms = run_torch_reference(*torch_script, *opts, r.threads);
    std::printf("  PyTorch        %.1f ms per step (mean; %s, same run) -> nerp is %.2fx faster\n",
                torch_ms, torch_script->c_str(), torch_ms / r.median_ms);
  });

  struct GemmArgs {
    std::vector<std::string> sizes;
    int threads = 1;
    int reps = 20;
  };
  auto gargs = std::make_shared<GemmArgs>();
  CLI::App* gm = bench->add_subcommand(
      "gemm",
      "Float GEMM C = A op(B) through Eigen's kernel, OpenBLAS and nerp's path (core/gemm.h: "
      "the size rule that picks one of them), same operands, same run; prints GFLOP/s medians "
      "and nerp's rate as a fraction of the faster kernel");
  gm->add_option("--sizes", gargs->sizes,
                 "Shapes MxKxN, a trailing t transposes B (default: the training step's, the "
                 "planner's and the collision net's products)");
  gm->add_option("--threads", gargs->threads, "Threads (0 = all cores)")->capture_default_str();
  gm->add_option("--reps", gargs->reps, "Work per kernel, in units of 0.1 GFLOP (>= 5 runs)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  gm->callback([gargs] {
    NERP_CHECK(gargs->threads >= 0,
               "--threads must be >= 0, got " + std::to_string(gargs->threads));
    configure_runtime(gargs->threads);
    std::vector<GemmShape> shapes;
    for (const std::string& s : gargs->sizes) shapes.push_back(parse_gemm_shape(s));
    if (shapes.empty()) shapes = default_gemm_shapes();
    const auto rows = bench_gemm(shapes, gargs->reps);
    std::fputs(format_gemm_report(rows, runtime_threads()).c_str(), stdout);
  });
}

}  // namespace nerp::cli
