#include "train/core_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "nn/checkpoint.h"
#include "nn/state_dict.h"
#include "train/collate.h"
#include "train/curve_plot.h"
#include "train/run_folder.h"

namespace nerp::train {
namespace {

namespace fs = std::filesystem;

const char* kCsvHeader =
    "step,epoch,loss,selector_loss,delta_loss,goal_loss,val_loss,val_selector_top1,"
    "val_delta_error_goal,val_delta_error_storage,val_goal_auc,lr,graphs_per_s\n";

// Everything the loop needs to continue exactly where it stopped.
struct LoopState {
  std::int64_t step = 0;
  int epoch = 0;
  std::size_t pos = 0;  // samples of this epoch's permutation already consumed
  double best_val = std::numeric_limits<double>::infinity();
  double sum[4] = {0, 0, 0, 0};  // running train losses since the last log row
  std::int64_t sum_count = 0;
};

nn::CheckpointMeta to_meta(const LoopState& s, const Rng& dropout) {
  nn::CheckpointMeta m;
  m.step = s.step;
  m.values["train.epoch"] = std::to_string(s.epoch);
  m.values["train.pos"] = std::to_string(s.pos);
  m.values["train.best_val"] = exact(s.best_val);
  for (int k = 0; k < 4; ++k) m.values["train.sum" + std::to_string(k)] = exact(s.sum[k]);
  m.values["train.sum_count"] = std::to_string(s.sum_count);
  m.values["rng.dropout"] = dropout.state();
  return m;
}

LoopState from_meta(const nn::CheckpointMeta& m, Rng& dropout, const std::string& path) {
  LoopState s;
  s.step = m.step;
  s.epoch = static_cast<int>(parse_exact(m.values, "train.epoch", path));
  s.pos = static_cast<std::size_t>(parse_exact(m.values, "train.pos", path));
  s.best_val = parse_exact(m.values, "train.best_val", path);
  for (int k = 0; k < 4; ++k)
    s.sum[k] = parse_exact(m.values, "train.sum" + std::to_string(k), path);
  s.sum_count = static_cast<std::int64_t>(parse_exact(m.values, "train.sum_count", path));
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

  Rng root(cfg.seed);
  Rng init = root.split("init");
  Rng dropout = root.split("dropout");
  const Rng shuffle = root.split("shuffle");
  const Rng negatives = root.split("goal_negatives");  // split by step: nothing to checkpoint
  nn::NerpModel<float> model(cfg.model, init);
  model.train();
  nn::Adagrad<float> optim(model.named_parameters(), cfg.optim);

  LoopState st;
  if (resume) {
    const std::string ckpt = latest_checkpoint(run_dir);
    NERP_CHECK(!ckpt.empty(), run_dir + ": --resume needs a checkpoint in " +
                                  (dir / "checkpoints").string() + ", found none");
    st = from_meta(nn::load_checkpoint(ckpt, model, optim), dropout, ckpt);
    truncate_metrics(metrics_path, st.step, kCsvHeader);
    logging::info("resuming ", run_dir, " from step ", st.step, " (epoch ", st.epoch, ")");
  } else {
    atomic_write((dir / "config.yaml").string(), config_yaml);
    atomic_write(metrics_path, std::string(kCsvHeader));
  }

  const std::size_t n = train.size();
  const std::int64_t steps_per_epoch =
      static_cast<std::int64_t>((n + static_cast<std::size_t>(cfg.batch) - 1) / cfg.batch);
  const std::int64_t total_steps = steps_per_epoch * cfg.epochs;
  CheckpointRing ring(run_dir, cfg.keep_checkpoints);

  auto save = [&](const std::string& path) {
    nn::save_checkpoint(path, model, optim, to_meta(st, dropout));
  };
  auto save_step_checkpoint = [&] {
    const std::string path = ring.path_for(st.step);
    save(path);
    ring.added(path);
  };
  CoreMetrics last_val;
  bool have_val = false;
  bool plot_pending = false;  // redraw curves.png after the validation row is written
  auto validate = [&] {
    if (val.empty()) return;
    last_val = evaluate(model, val, cfg.batch, cfg.storage);
    have_val = true;
    plot_pending = true;
    if (last_val.loss < st.best_val) {
      st.best_val = last_val.loss;
      save((dir / "best.safetensors").string());
    }
  };

  ProgressBar bar("train", total_steps);
  if (!show_progress) ProgressBar::set_quiet(true);
  bar.tick(st.step);
  CoreRunResult result;
  auto window_start = std::chrono::steady_clock::now();
  std::int64_t window_graphs = 0;

  while (st.epoch < cfg.epochs && !result.interrupted) {
    // The epoch's order depends only on the seed and the epoch: nothing to store for resume.
    std::vector<std::int32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::int32_t>(i);
    Rng epoch_rng = shuffle.split(static_cast<std::uint64_t>(st.epoch));
    epoch_rng.shuffle(order);
    while (st.pos < n) {
      std::vector<const CoreSample*> part;
      for (std::size_t i = st.pos; i < std::min(n, st.pos + cfg.batch); ++i)
        part.push_back(&train[order[i]]);
      CoreBatch b = collate(part, cfg.storage);
      if (cfg.goal_negatives.count > 0) {
        Rng step_rng = negatives.split(static_cast<std::uint64_t>(st.step));
        add_goal_negatives(b, cfg.goal_negatives, step_rng);
      }
      optim.zero_grad();
      const auto loss = model.loss(b.graphs, ag::Var<float>(b.x), b.targets, dropout);
      const double parts[4] = {loss.total.item(), loss.selector.item(), loss.delta.item(),
                               loss.goal.item()};
      NERP_CHECK(std::isfinite(parts[0]), "training diverged: loss is " + fmt(parts[0]) +
                                              " at step " + std::to_string(st.step + 1));
      loss.total.backward();
      optim.step();
      st.pos += part.size();
      st.step += 1;
      for (int k = 0; k < 4; ++k) st.sum[k] += parts[k];
      st.sum_count += 1;
      window_graphs += static_cast<std::int64_t>(part.size());
      bar.tick();

      const bool epoch_end = st.pos >= n;
      const bool do_val = st.step % cfg.val_every == 0 || epoch_end;
      if (do_val) validate();
      if (st.step % cfg.log_every == 0 || do_val) {
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start).count();
        std::string row = std::to_string(st.step) + "," + std::to_string(st.epoch) + ",";
        for (int k = 0; k < 4; ++k) row += fmt(st.sum[k] / st.sum_count) + ",";
        if (do_val && have_val)
          row += fmt(last_val.loss) + "," + fmt(last_val.selector_top1) + "," +
                 fmt(last_val.delta_error_goal) + "," + fmt(last_val.delta_error_storage) + "," +
                 fmt(last_val.goal_auc) + ",";
        else
          row += ",,,,,";
        row += fmt(cfg.optim.lr) + "," + fmt(window_graphs / std::max(secs, 1e-9)) + "\n";
        append_line(metrics_path, row);
        if (plot_pending) {
          plot_training_curves(metrics_path, (dir / "curves.png").string());
          plot_pending = false;
        }
        bar.set_postfix("loss " + fmt(st.sum[0] / st.sum_count) +
                        (have_val ? " val " + fmt(last_val.loss) : ""));
        for (double& s : st.sum) s = 0;
        st.sum_count = 0;
        window_graphs = 0;
        window_start = std::chrono::steady_clock::now();
      }
      if (epoch_end) {
        st.epoch += 1;
        st.pos = 0;
      }
      if (st.step % cfg.checkpoint_every == 0 || epoch_end) save_step_checkpoint();
      if (interrupted()) {
        save_step_checkpoint();
        result.interrupted = true;
        break;
      }
      if (epoch_end) break;
    }
  }
  bar.finish();
  plot_training_curves(metrics_path, (dir / "curves.png").string());
  // Every epoch ends with a checkpoint, so a finished run needs only the inference weights.
  if (!result.interrupted) nn::save_weights(model, (dir / "model.safetensors").string());
  if (!have_val) validate();
  result.steps = st.step;
  result.val = last_val;
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  nlohmann::json run;
  run["nerp_version"] = version_string();
  run["seed"] = cfg.seed;
  run["status"] = result.interrupted ? "interrupted" : "finished";
  run["steps"] = st.step;
  run["epochs"] = st.epoch;
  run["train_samples"] = train.size();
  run["val_samples"] = val.size();
  run["parameters"] = model.num_parameters();
  run["threads"] = runtime_threads();
  run["final_val"] = {{"loss", last_val.loss},
                      {"selector_top1", last_val.selector_top1},
                      {"delta_error_goal_m", last_val.delta_error_goal},
                      {"delta_error_storage_m", last_val.delta_error_storage},
                      {"goal_auc", last_val.goal_auc}};
  atomic_write((dir / "run.json").string(), run.dump(2) + "\n");
  return result;
}

}  // namespace nerp::train
