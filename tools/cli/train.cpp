// nerp train: trains the NeRP core nets from a config and a dataset, or resumes a run.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "subcommands.h"
#include "train/core_trainer.h"
#include "train/dataset_samples.h"

namespace nerp::cli {
namespace {

struct TrainArgs {
  std::string config, data, out, resume;
  std::vector<std::string> overrides;
  bool quiet = false;
};

void run_train(const TrainArgs& a) {
  namespace fs = std::filesystem;
  NERP_CHECK(a.resume.empty() != a.out.empty(),
             "give exactly one of --out RUN (a new run) and --resume RUN (continue one)");
  const bool resume = !a.resume.empty();
  const std::string run_dir = resume ? a.resume : a.out;
  std::string config_path = a.config;
  if (resume) {
    // A resumed run keeps its own config; --config must not silently replace it.
    NERP_CHECK(a.config.empty(), "--resume uses " + run_dir +
                                     "/config.yaml; do not pass --config (overrides are allowed)");
    config_path = (fs::path(run_dir) / "config.yaml").string();
    NERP_CHECK(fs::exists(config_path), run_dir + ": not a run folder (no config.yaml)");
  }
  NERP_CHECK(!config_path.empty(), "--config FILE is required for a new run");
  Config cfg = Config::load(config_path);
  for (const auto& o : a.overrides) cfg.apply_override(o);
  // The dataset path becomes part of the resolved config, so --resume needs no --data.
  if (!a.data.empty()) cfg.apply_override("data.path=" + nlohmann::json(a.data).dump());
  const std::string data_dir = cfg.get_string("data.path", "");
  NERP_CHECK(!data_dir.empty(), "--data DIR is required (or data.path in the config)");
  const auto tc = train::CoreTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  if (!resume && fs::exists(fs::path(run_dir) / "config.yaml"))
    throw Error(run_dir + ": already holds a run; use --resume " + run_dir + " or another --out");

  install_interrupt_handler();
  logging::info(version_string(), ": reading ", data_dir);
  const auto split = train::load_split(data_dir, tc.val_fraction, tc.seed, !a.quiet);
  logging::info(split.stats.problems, " problems (", split.stats.failed_problems,
                " failed by the expert, not used), ", split.train.size(), " train / ",
                split.val.size(), " validation samples, ", split.stats.unseen_moved,
                " steps skipped (moved object not seen)");
  const auto r =
      train::train_core(tc, cfg.dump(), split.train, split.val, run_dir, resume, !a.quiet);
  std::printf(
      "%s after %lld steps (%.0f s): val loss %.4f, selector top-1 %.3f, delta error goal %.4f m "
      "storage %.4f m, goal AUC %.3f\n",
      r.interrupted ? "interrupted (checkpoint saved; continue with --resume)" : "finished",
      static_cast<long long>(r.steps), r.seconds, r.val.loss, r.val.selector_top1,
      r.val.delta_error_goal, r.val.delta_error_storage, r.val.goal_auc);
  if (r.interrupted) std::exit(130);
}

}  // namespace

void register_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train the NeRP core nets (k-GNN encoder, selector, delta-proposal, goal net; eq. 9, "
      "Adagrad) on a dataset from `nerp datagen`. Writes RUN/config.yaml, metrics.csv, "
      "curves.png, checkpoints/, best.safetensors, model.safetensors, run.json. Ctrl-C saves a "
      "checkpoint; --resume RUN continues exactly where it stopped.");
  cmd->add_option("--config", a->config, "Training config (e.g. configs/train/nerp.yaml)");
  cmd->add_option("--data", a->data, "Dataset folder written by nerp datagen");
  cmd->add_option("--out", a->out, "New run folder (must not hold a run)");
  cmd->add_option("--resume", a->resume,
                  "Continue the run in this folder from its newest checkpoint");
  cmd->add_flag("--quiet", a->quiet, "No progress bars");
  cmd->add_option("overrides", a->overrides,
                  "Config overrides key.sub=value (e.g. train.epochs=5)");
  cmd->callback([a] { run_train(*a); });
}

}  // namespace nerp::cli
