// nerp eval: the paper's Tables I-III — methods (NeRP, its ablations, the baselines) on problem
// sets from `nerp datagen`, over several evaluation seeds. The work is in plan/eval_harness.h.
#include <cstdio>
#include <thread>

#include "core/distributed.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/runtime.h"
#include "plan/eval_harness.h"
#include "subcommands.h"

namespace nerp::cli {

void register_eval(CLI::App& app) {
  struct Args {
    std::string config, out;
    int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    bool resume = false, quiet = false, allow_version_change = false;
    std::vector<std::string> overrides;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "eval",
      "Evaluate planners on rearrangement problem sets, as the paper's Tables I-III: every "
      "method of the config (policy: expert | nerp | heuristic | random, with NeRP's ablation "
      "switches as planner_overrides) on the first `problems` problems of every problem set, "
      "once per evaluation seed, in simulation with the teleport executor, or the simulated "
      "Panda (grasp, MPPI, place) for methods with executor: panda (settings: section panda).\n"
      "Writes into --out: episodes.jsonl (one line per episode), results.json, results.csv and "
      "results.md (a paper-shaped table: success rate at 5 mm, 1 cm and 2 cm, planning steps "
      "and final error over the successful episodes, time per decision, mean ± std over the "
      "seeds, the paper's numbers beside ours; then the failed executions per method by mode: "
      "no grasp, no ik, collision, drop, timeout, placement), results.png (the success rates "
      "as bars with the seeds' std and the paper's numbers as black diamonds), config.yaml and "
      "eval.json.\n"
      "Episode (set, method, seed, problem) uses Rng(seed).split(problem), so results do not "
      "depend on --jobs. Ctrl-C stops cleanly; rerun with --resume to finish (recorded episodes "
      "are skipped; `problems`, `seeds` and `only` may change on resume). Under mpirun (mpirun "
      "-np N nerp eval ...) the episodes are dealt one at a time to the --jobs workers of every "
      "rank and rank 0 writes the folder; the records equal a one-process run's. Every episode "
      "records "
      "the nerp version (git commit) and a SHA-256 of its method's model files; --resume "
      "refuses to add episodes of another build or other models to a folder unless "
      "--allow-version-change is given (recorded in eval.json). A missing problem set is "
      "reported with the `nerp datagen` command that makes it; a validation set "
      "(configs/datagen-val.yaml) and a test set of one datagen seed are refused.\n"
      "Examples:\n"
      "  nerp eval --config configs/eval/table1.yaml --out runs/eval-table1 runs=/work/runs\n"
      "  nerp eval --config configs/eval/table1.yaml --out runs/t1-small problems=50 "
      "only=[expert,heuristic]\n"
      "  nerp eval --config configs/eval/table3.yaml --out runs/eval-table3 --resume");
  c->add_option("--config", a->config, "Evaluation YAML (configs/eval/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--out", a->out, "Run folder (created; nothing is written elsewhere)")->required();
  c->add_option("--jobs", a->jobs, "Worker threads (episodes in parallel; 1 GEMM thread each)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  c->add_flag("--resume", a->resume, "Continue the evaluation recorded in --out");
  c->add_flag("--allow-version-change", a->allow_version_change,
              "With --resume: continue although the recorded episodes were made by another nerp "
              "build or with other model files (recorded in eval.json)");
  c->add_flag("-q,--quiet", a->quiet, "No progress bar");
  c->add_option("overrides", a->overrides,
                "Config overrides key.sub=value, e.g. problems=50 seeds=[1,2,3] runs=/work/runs "
                "only=[expert,nerp] methods.nerp.planner_overrides=[n_rollouts=8] "
                "episode.perception.segmentation.method=oracle (every method) "
                "methods.heuristic.episode_overrides=[max_failed_executions=5] (one method) "
                "methods.nerp.executor=panda panda.mppi.samples=32");
  c->callback([a] {
    const plan::EvalConfig cfg = plan::EvalConfig::load(a->config, a->overrides);
    install_interrupt_handler();
    plan::EvalOptions opts;
    opts.out_dir = a->out;
    warn_if_oversubscribed(a->jobs, "--jobs");
    opts.jobs = a->jobs;
    opts.resume = a->resume;
    opts.allow_version_change = a->allow_version_change;
    opts.progress_bar = !a->quiet;
    const plan::EvalReport r = plan::run_evaluation(cfg, opts);
    if (!dist::is_root()) {  // rank 0 reports the job
      if (r.interrupted) throw CLI::RuntimeError(130);
      return;
    }
    std::printf("%s", plan::results_markdown(r.summary, "").c_str());
    std::printf(
        "\neval: %lld of %lld episodes recorded (%lld run now, %lld reused, %lld errors); "
        "%.1f s -> %s/results.md\n",
        static_cast<long long>(r.episodes_reused + r.episodes_run),
        static_cast<long long>(r.episodes_total), static_cast<long long>(r.episodes_run),
        static_cast<long long>(r.episodes_reused), static_cast<long long>(r.episode_errors),
        r.seconds, a->out.c_str());
    if (r.interrupted) {
      logging::warn("interrupted: rerun the same command with --resume to finish");
      throw CLI::RuntimeError(130);
    }
  });
}

}  // namespace nerp::cli
