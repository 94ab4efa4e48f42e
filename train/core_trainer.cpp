#include "train/core_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/folder_lock.h"
#include "core/log.h"
#include "core/runtime.h"
#include "nn/checkpoint.h"
#include "nn/state_dict.h"
#include "train/collate.h"
#include "train/curve_plot.h"
#include "train/run_folder.h"
#include "train/train_loop.h"

namespace nerp::train {
namespace {

namespace fs = std::filesystem;

const char* kCsvHeader =
    "step,epoch,loss,selector_loss,delta_loss,goal_loss,val_loss,val_selector_top1,"
    "val_delta_error_goal,val_delta_error_storage,val_goal_auc,lr,graphs_per_s\n";

// Everything the loop needs to continue exactly where it stopped.
struct LoopState {
  LoopPosition at;
  double sum[4] = {0, 0, 0, 0};  // running train losses since the last log row
};

nn::CheckpointMeta to_meta(const LoopState& s, const Rng& dropout, double seconds) {
  nn::CheckpointMeta m;
  m.step = s.at.step;
  m.values["train.epoch"] = std::to_string(s.at.epoch);
  m.values["train.pos"] = std::to_string(s.at.pos);
  m.values["train.best_val"] = exact(s.at.best_val);
  for (int k = 0; k < 4; ++k) m.values["train.sum" + std::to_string(k)] = exact(s.sum[k]);
  m.values["train.sum_count"] = std::to_string(s.at.sum_count);
  m.values["train.seconds"] = exact(seconds);
  m.values["rng.dropout"] = dropout.state();
  return m;
}

LoopState from_meta(const nn::CheckpointMeta& m, Rng& dropout, const std::string& path) {
  LoopState s;
  s.at.step = m.step;
  s.at.epoch = static_cast<int>(parse_exact(m.values, "train.epoch", path));
  s.at.pos = static_cast<std::size_t>(parse_exact(m.values, "train.pos", path));
  s.at.best_val = parse_exact(m.values, "train.best_val", path);
  for (int k = 0; k < 4; ++k)
    s.sum[k] = parse_exact(m.values, "train.sum" + std::to_string(k), path);
  s.at.sum_count = static_cast<std::int64_t>(parse_exact(m.values, "train.sum_count", path));
  // Checkpoints written before the loop time was stored count their earlier time as 0.
  s.at.train_seconds =
      m.values.count("train.seconds") ? parse_exact(m.values, "train.seconds", path) : 0.0;
  auto it = m.values.find("rng.dropout");
  NERP_CHECK(it != m.values.end(), path + ": checkpoint metadata lacks 'rng.dropout'");
  dropout.set_state(it->second);
  return s;
}

}  // namespace

CoreRunResult train_core(const CoreTrainConfig& cfg, const std::string& config_yaml,
                         const std::vector<CoreSample>& train, const std::vector<CoreSample>& val,
                         const std::string& run_dir, bool resume, bool show_progress) {
  NERP_CHECK(!train.empty(), "train_core: no training samples");
  const auto t_start = std::chrono::steady_clock::now();
  configure_runtime(cfg.threads);
  const fs::path dir(run_dir);
  const std::string metrics_path = (dir / "metrics.csv").string();
  if (!resume) refuse_existing_run(run_dir);
  fs::create_directories(dir / "checkpoints");
  const FolderLock lock(run_dir, "nerp train");

  Rng root(cfg.seed);
  Rng init = root.split("init");
  Rng dropout = root.split("dropout");
  const Rng shuffle = root.split("shuffle");
  const Rng negatives = root.split("goal_negatives");  // split by step: nothing to checkpoint
  nn::NerpModel<float> model(cfg.model, init);
  model.train();
  nn::Adagrad<float> optim(model.named_parameters(), cfg.optim);

  LoopState st;
  // A run stopped before its first checkpoint (a full disk, a kill) resumes from step 0: the
  // nets start from the seeded init, so that is the uninterrupted run.
  const std::string ckpt = resume ? latest_checkpoint(run_dir) : std::string();
  if (resume && ckpt.empty()) {
    NERP_CHECK(fs::exists(dir / "config.yaml"),
               run_dir + ": --resume needs a run folder (config.yaml and checkpoints/), found " +
                   "neither");
    logging::info(run_dir, ": no checkpoint yet, starting from step 0 with its config.yaml");
    truncate_metrics(metrics_path, -1, kCsvHeader);
  } else if (resume) {
    st = from_meta(nn::load_checkpoint(ckpt, model, optim), dropout, ckpt);
    truncate_metrics(metrics_path, st.at.step, kCsvHeader);
    logging::info("resuming ", run_dir, " from step ", st.at.step, " (epoch ", st.at.epoch, ")");
  } else {
    atomic_write((dir / "config.yaml").string(), config_yaml);
    atomic_write(metrics_path, std::string(kCsvHeader));
  }

  const std::size_t n = train.size();
  const std::int64_t steps_per_epoch =
      static_cast<std::int64_t>((n + static_cast<std::size_t>(cfg.batch) - 1) / cfg.batch);
  const std::int64_t total_steps = steps_per_epoch * cfg.epochs;
  CheckpointRing ring(run_dir, cfg.keep_checkpoints);
  TrainingLoop loop(st.at, total_steps, show_progress);

  // A checkpoint carries the training time so far (resume continues the count); best.safetensors
  // is an output and carries none, so the same config and seed give the same bytes.
  auto save = [&](const std::string& path, bool with_time = true) {
    nn::CheckpointMeta meta = to_meta(st, dropout, loop.train_seconds());
    if (!with_time) meta.values.erase("train.seconds");
    nn::save_checkpoint(path, model, optim, meta);
  };
  CoreMetrics last_val;
  bool have_val = false;
  bool plot_pending = false;  // redraw curves.png after the validation row is written
  auto validate = [&] {
    if (val.empty()) return;
    last_val = evaluate(model, val, cfg.batch, cfg.storage);
    have_val = true;
    plot_pending = true;
    if (last_val.loss < st.at.best_val) {
      st.at.best_val = last_val.loss;
      save((dir / "best.safetensors").string(), /*with_time=*/false);
    }
  };

  std::vector<std::int32_t> order(n);
  LoopSteps steps;
  // The epoch's order depends only on the seed and the epoch: nothing to store for resume.
  steps.begin_epoch = [&](int epoch) {
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(i);
    Rng epoch_rng = shuffle.split(static_cast<std::uint64_t>(epoch));
    epoch_rng.shuffle(order);
  };
  steps.train_step = [&] {
    std::vector<const CoreSample*> part;
    for (std::size_t i = st.at.pos; i < std::min(n, st.at.pos + cfg.batch); ++i)
      part.push_back(&train[order[i]]);
    CoreBatch b = collate(part, cfg.storage);
    if (cfg.goal_negatives.count > 0) {
      Rng step_rng = negatives.split(static_cast<std::uint64_t>(st.at.step));
      add_goal_negatives(b, cfg.goal_negatives, step_rng);
    }
    optim.zero_grad();
    const auto loss = model.loss(b.graphs, ag::Var<float>(b.x), b.targets, dropout);
    const double parts[4] = {loss.total.item(), loss.selector.item(), loss.delta.item(),
                             loss.goal.item()};
    NERP_CHECK(std::isfinite(parts[0]), "training diverged: loss is " + fmt(parts[0]) +
                                            " at step " + std::to_string(st.at.step + 1));
    loss.total.backward();
    optim.step();
    for (int k = 0; k < 4; ++k) st.sum[k] += parts[k];
    return part.size();
  };
  steps.validate = validate;
  steps.write_row = [&](bool validated, double graphs_per_s) {
    const auto count = static_cast<double>(st.at.sum_count);
    std::string row = std::to_string(st.at.step) + "," + std::to_string(st.at.epoch) + ",";
    for (int k = 0; k < 4; ++k) row += fmt(st.sum[k] / count) + ",";
    if (validated && have_val)
      row += fmt(last_val.loss) + "," + fmt(last_val.selector_top1) + "," +
             fmt(last_val.delta_error_goal) + "," + fmt(last_val.delta_error_storage) + "," +
             fmt(last_val.goal_auc) + ",";
    else
      row += ",,,,,";
    row += fmt(cfg.optim.lr) + "," + fmt(graphs_per_s) + "\n";
    append_line(metrics_path, row);
    if (plot_pending) {
      plot_training_curves(metrics_path, (dir / "curves.png").string());
      plot_pending = false;
    }
    loop.bar().set_postfix("loss " + fmt(st.sum[0] / count) +
                           (have_val ? " val " + fmt(last_val.loss) : ""));
    for (double& x : st.sum) x = 0;
  };
  steps.checkpoint = [&] { ring.save(st.at.step, [&](const std::string& p) { save(p); }); };

  CoreRunResult result;
  result.interrupted = loop.run(LoopCadence::of(cfg), n, steps);
  loop.finish();
  plot_training_curves(metrics_path, (dir / "curves.png").string());
  // Every epoch ends with a checkpoint, so a finished run needs only the inference weights.
  if (!result.interrupted) nn::save_weights(model, (dir / "model.safetensors").string());
  if (!have_val) validate();
  result.steps = st.at.step;
  result.val = last_val;
  result.train_seconds = loop.train_seconds();
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  nlohmann::json run;
  run["nerp_version"] = version_string();
  run["seed"] = cfg.seed;
  run["status"] = result.interrupted ? "interrupted" : "finished";
  run["steps"] = st.at.step;
  run["epochs"] = st.at.epoch;
  run["train_samples"] = train.size();
  run["val_samples"] = val.size();
  run["parameters"] = model.num_parameters();
  run["threads"] = runtime_threads();
  run["train_seconds"] = result.train_seconds;
  run["final_val"] = {{"loss", last_val.loss},
                      {"selector_top1", last_val.selector_top1},
                      {"delta_error_goal_m", last_val.delta_error_goal},
                      {"delta_error_storage_m", last_val.delta_error_storage},
                      {"goal_auc", last_val.goal_auc}};
  atomic_write((dir / "run.json").string(), run.dump(2) + "\n");
  return result;
}

}  // namespace nerp::train
