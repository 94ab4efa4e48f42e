#include "train/core_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/atomic_file.h"
#include "core/distributed.h"
#include "core/folder_lock.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/runtime.h"
#include "nn/checkpoint.h"
#include "nn/state_dict.h"
#include "train/collate.h"
#include "train/curve_plot.h"
#include "train/data_parallel.h"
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
  // An MPI job (docs/design.md §16, train/data_parallel.h): every rank holds the model and the
  // optimiser and takes its share of every batch; rank 0 alone writes the run folder.
  const bool rank0 = dist::is_root(), parallel = dist::size() > 1;
  dist::check_same("the training configuration, --out and --resume",
                   config_yaml + "\n" + fs::absolute(dir).string() + "\n" + std::to_string(resume) +
                       " " + std::to_string(train.size()) + " " + std::to_string(val.size()));
  std::optional<FolderLock> lock;
  std::string error;
  const std::size_t last_batch = train.size() % static_cast<std::size_t>(cfg.batch);
  if (parallel && (cfg.batch < dist::size() ||
                   (last_batch != 0 && last_batch < static_cast<std::size_t>(dist::size()))))
    error = "train.batch: " + std::to_string(cfg.batch) +
            " samples per batch (the last of an epoch: " +
            std::to_string(last_batch == 0 ? cfg.batch : last_batch) + ") cannot be shared among " +
            std::to_string(dist::size()) + " MPI ranks (every rank needs a sample of every batch)";
  std::string ckpt;  // rank 0's newest checkpoint of a resumed run
  if (rank0 && error.empty()) {
    try {
      if (!resume) refuse_existing_run(run_dir);
      fs::create_directories(dir / "checkpoints");
      lock.emplace(run_dir, "nerp train");
      if (resume) ckpt = latest_checkpoint(run_dir);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  dist::check_all(error);
  ckpt = dist::broadcast(ckpt);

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
  try {
    if (!rank0) {
      if (!ckpt.empty()) st = from_meta(nn::load_checkpoint(ckpt, model, optim), dropout, ckpt);
    } else if (resume && ckpt.empty()) {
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
  } catch (const std::exception& e) {
    error = e.what();
  }
  dist::check_all(error);

  const std::size_t n = train.size();
  const std::int64_t steps_per_epoch =
      static_cast<std::int64_t>((n + static_cast<std::size_t>(cfg.batch) - 1) / cfg.batch);
  const std::int64_t total_steps = steps_per_epoch * cfg.epochs;
  std::optional<CheckpointRing> ring;
  if (rank0) ring.emplace(run_dir, cfg.keep_checkpoints);
  TrainingLoop loop(st.at, total_steps, show_progress && rank0);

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
    if (val.empty() || !rank0) return;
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
  bool stop = false;             // Ctrl-C on any rank, agreed in the step's allreduce
  double allreduce_seconds = 0;  // this invocation's, waiting for the slowest rank included
  const auto params = model.named_parameters();
  steps.train_step = [&] {
    std::vector<const CoreSample*> global;
    for (std::size_t i = st.at.pos; i < std::min(n, st.at.pos + cfg.batch); ++i)
      global.push_back(&train[order[i]]);
    // One rank: the whole batch. Several: this rank's share, whose losses sum to the batch's.
    const RankShare mine = parallel ? rank_share(global.size()) : RankShare{0, global.size()};
    const std::vector<const CoreSample*> part(global.begin() + mine.first,
                                              global.begin() + mine.last);
    const nn::BatchShare share =
        batch_share(global, mine, cfg.model.storage_delta_weight, cfg.goal_negatives.count);
    CoreBatch b = collate(part, cfg.storage);
    if (cfg.goal_negatives.count > 0) {
      Rng step_rng = negatives.split(static_cast<std::uint64_t>(st.at.step));
      const auto [before, after] = goal_moves_around(global, mine);
      add_goal_negatives(b, cfg.goal_negatives, step_rng, before, after);
    }
    optim.zero_grad();
    const auto loss = model.loss(b.graphs, ag::Var<float>(model_input(b, cfg.model)), b.targets,
                                 dropout, parallel ? &share : nullptr);
    loss.total.backward();
    // The loss parts and the stop flag ride along with the gradients.
    std::vector<float> extra{loss.total.item(), loss.selector.item(), loss.delta.item(),
                             loss.goal.item(), interrupted() ? 1.0f : 0.0f};
    const auto r0 = std::chrono::steady_clock::now();
    allreduce_gradients(params, extra);
    allreduce_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    stop = extra[4] > 0;
    const double parts[4] = {extra[0], extra[1], extra[2], extra[3]};
    NERP_CHECK(std::isfinite(parts[0]), "training diverged: loss is " + fmt(parts[0]) +
                                            " at step " + std::to_string(st.at.step + 1));
    optim.step();
    for (int k = 0; k < 4; ++k) st.sum[k] += parts[k];
    return global.size();
  };
  steps.stop = [&] { return stop; };
  steps.validate = validate;
  steps.write_row = [&](bool validated, double graphs_per_s) {
    if (!rank0) {
      for (double& x : st.sum) x = 0;
      return;
    }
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
  steps.checkpoint = [&] {
    check_same_weights(params);
    if (rank0) ring->save(st.at.step, [&](const std::string& p) { save(p); });
  };

  CoreRunResult result;
  result.interrupted = loop.run(LoopCadence::of(cfg), n, steps);
  loop.finish();
  result.steps = st.at.step;
  if (!rank0) return result;  // rank 0 writes the outputs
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
  run["ranks"] = dist::size();
  // This invocation's time in the gradient allreduce, waiting for the slowest rank included.
  run["allreduce_seconds"] = allreduce_seconds;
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
