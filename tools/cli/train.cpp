// nerp train: trains the NeRP core nets or the collision net (config key `task`) from a config
// and a dataset, or resumes a run.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/distributed.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "subcommands.h"
#include "train/collision_pairs_file.h"
#include "train/collision_trainer.h"
#include "train/core_trainer.h"
#include "train/dataset_samples.h"

namespace nerp::cli {
namespace {

struct TrainArgs {
  std::string config, data, out, resume;
  std::vector<std::string> overrides;
  bool quiet = false;
};

// Rank 0's verdict on the run folder before the data is read (every rank ends on an error).
void refuse_existing_run(const std::string& run_dir) {
  std::string error;
  if (dist::is_root()) try {
      train::refuse_existing_run(run_dir);
    } catch (const std::exception& e) {
      error = e.what();
    }
  dist::check_all(error);
}

void run_core(const TrainArgs& a, Config& cfg, bool resume, const std::string& run_dir,
              const std::string& data_dir) {
  const auto tc = train::CoreTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  if (!resume) refuse_existing_run(run_dir);

  install_interrupt_handler();
  logging::info(version_string(), ": reading ", data_dir,
                dist::size() > 1 ? " (on each of " + std::to_string(dist::size()) +
                                       " MPI ranks, each with its share of every batch)"
                                 : std::string());
  const bool progress = !a.quiet && dist::is_root();
  const auto split = train::load_split(data_dir, tc.val_fraction, tc.seed, progress, tc.samples);
  logging::info(split.stats.problems, " problems (", split.stats.failed_problems,
                " failed by the expert, not used), ", split.train.size(), " train / ",
                split.val.size(), " validation samples, ", split.stats.unseen_moved,
                " steps skipped (moved object not seen)");
  if (tc.samples.alignment == train::SampleAlignment::kFeatures)
    logging::info("feature alignment: ", split.stats.unmatched_moved, " steps skipped (moved ",
                  "object unmatched), ", split.stats.mismatched_moved, " skipped (moved object ",
                  "mispaired), ", split.stats.mismatched_nodes, " mispaired nodes kept");
  const auto r =
      train::train_core(tc, cfg.dump(), split.train, split.val, run_dir, resume, progress);
  if (!dist::is_root()) {  // rank 0 reports the run
    if (r.interrupted) throw CLI::RuntimeError(130);
    return;
  }
  std::printf(
      "%s after %lld steps (%.0f s): val loss %.4f, selector top-1 %.3f, delta error goal %.4f m "
      "storage %.4f m, goal AUC %.3f\n",
      r.interrupted ? "interrupted (checkpoint saved; continue with --resume)" : "finished",
      static_cast<long long>(r.steps), r.seconds, r.val.loss, r.val.selector_top1,
      r.val.delta_error_goal, r.val.delta_error_storage, r.val.goal_auc);
  if (r.interrupted) throw CLI::RuntimeError(130);
}

void run_collision(const TrainArgs& a, Config& cfg, bool resume, const std::string& run_dir,
                   const std::string& data_dir) {
  const auto tc = train::CollisionTrainConfig::from(cfg);
  cfg.check_unknown_keys();
  dist::check_all(dist::size() > 1 ? a.config +
                                         ": task: collision trains on one process (under "
                                         "mpirun only the core nets' trainer shares its batches)"
                                   : "");
  if (!resume) train::refuse_existing_run(run_dir);
  install_interrupt_handler();
  train::CollisionData data;
  const std::string pairs_path = (std::filesystem::path(run_dir) / "pairs.safetensors").string();
  // A run stopped before its pairs were saved (a full disk) makes them again: they depend only
  // on the dataset, the pairs.* settings and the seed.
  if (resume && std::filesystem::exists(pairs_path)) {
    logging::info(version_string(), ": reading ", pairs_path, " and its clouds from ", data_dir);
    data = train::load_pairs(pairs_path, data_dir, !a.quiet);
    // The pairs are the run's data: a config that would have made other pairs is a mistake.
    for (const auto& [key, want] : train::describe(tc.pairs, tc.seed, tc.val_fraction)) {
      const auto it = data.params.find(key);
      const std::string shown = key == "pairs.seed"           ? "train.seed"
                                : key == "pairs.val_fraction" ? "data.val_fraction"
                                                              : key;
      NERP_CHECK(it != data.params.end() && it->second == want,
                 pairs_path + ": made with " + shown + " = " +
                     (it == data.params.end() ? std::string("?") : it->second) +
                     ", but the config says " + want + "; a run's pairs cannot change");
    }
  } else {
    logging::info(version_string(), ": making collision pairs from ", data_dir);
    data = train::generate_collision_pairs(data_dir, tc.pairs, tc.val_fraction, tc.seed, tc.threads,
                                           !a.quiet);
    if (data.interrupted) {
      std::printf("interrupted while making pairs; nothing written to %s\n", run_dir.c_str());
      std::exit(130);
    }
  }
  const auto& ps = data.stats;
  logging::info(ps.problems, " problems, ", ps.views, " views: ", ps.pairs, " pairs (",
                ps.colliding, " colliding; near ", ps.by_kind[0], ", far ", ps.by_kind[1],
                ", deep ", ps.by_kind[2], "; ", ps.unreachable, " draws given up), ",
                data.train.size(), " train / ", data.val.size(), " validation pairs");
  const auto r = train::train_collision(tc, cfg.dump(), data, run_dir, resume, !a.quiet);
  const auto& v = r.val;
  std::printf(
      "%s after %lld steps (%.0f s, %.0f s training in all): val loss %.4f, accuracy %.4f, "
      "precision %.4f, recall %.4f, AUC %.4f; accuracy |d| < 5 mm %.4f (%lld), 5 mm-2 cm %.4f "
      "(%lld), >= 2 cm %.4f (%lld)\n",
      r.interrupted ? "interrupted (checkpoint saved; continue with --resume)" : "finished",
      static_cast<long long>(r.steps), r.seconds, r.train_seconds, v.loss, v.accuracy, v.precision,
      v.recall, v.auc, v.acc_near, static_cast<long long>(v.near), v.acc_mid,
      static_cast<long long>(v.mid), v.acc_far, static_cast<long long>(v.far));
  const auto& g = r.gap_reference.metrics;
  if (g.pairs > 0)
    std::printf(
        "the same pairs by the observed gap alone (no net; best cut %.1f mm): accuracy %.4f, "
        "AUC %.4f; |d| < 5 mm %.4f, 5 mm-2 cm %.4f, >= 2 cm %.4f\n",
        1e3 * r.gap_reference.cut, g.accuracy, g.auc, g.acc_near, g.acc_mid, g.acc_far);
  if (r.interrupted) std::exit(130);
}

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
  // The dataset path becomes part of the resolved config, so --resume needs no --data; a
  // resumed run continues on its own dataset (config.yaml would otherwise name the wrong one).
  if (resume && !a.data.empty()) {
    const std::string had = cfg.get_string("data.path", "");
    std::error_code ec;
    NERP_CHECK(had.empty() || had == a.data || fs::equivalent(had, a.data, ec),
               "--data " + a.data + ": the run in " + run_dir + " trains on " + had +
                   " (its config.yaml data.path); a resumed run continues on its own dataset "
                   "(leave --data out, or start a new run with --out)");
  }
  if (!a.data.empty()) cfg.apply_override("data.path=" + nlohmann::json(a.data).dump());
  const std::string data_dir = cfg.get_string("data.path", "");
  NERP_CHECK(!data_dir.empty(), "--data DIR is required (or data.path in the config)");
  // Which nets: `task` is recorded in config.yaml, so --resume picks the same loop.
  const std::string task = cfg.get_string("task", "core", {"core", "collision"});
  if (task == "collision")
    run_collision(a, cfg, resume, run_dir, data_dir);
  else
    run_core(a, cfg, resume, run_dir, data_dir);
}

}  // namespace

void register_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train the NeRP core nets (task: core, the default: k-GNN encoder, selector, "
      "delta-proposal, goal net; eq. 9, Adagrad) or the collision net (task: collision, e.g. "
      "configs/train/collision.yaml: PointNet++ on pairs of observed clouds labelled by the "
      "true shapes) on a dataset from `nerp datagen`. Writes RUN/config.yaml, metrics.csv, "
      "curves.png, checkpoints/, best.safetensors, model.safetensors, run.json (and, for the "
      "collision net, pairs.safetensors). Ctrl-C saves a checkpoint; --resume RUN continues "
      "exactly where it stopped.");
  cmd->add_option("--config", a->config,
                  "Training config (configs/train/nerp.yaml, configs/train/collision.yaml)");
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
