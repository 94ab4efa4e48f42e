#include "train/collision_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "autograd/ops.h"
#include "core/atomic_file.h"
#include "core/folder_lock.h"
#include "core/log.h"
#include "core/runtime.h"
#include "nn/checkpoint.h"
#include "nn/state_dict.h"
#include "train/collision_batch.h"
#include "train/collision_pairs_file.h"
#include "train/curve_plot.h"
#include "train/run_folder.h"
#include "train/train_loop.h"

namespace nerp::train {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* kCsvHeader =
    "step,epoch,loss,accuracy,val_loss,val_accuracy,val_precision,val_recall,val_auc,"
    "val_acc_near,val_acc_mid,val_acc_far,lr,pairs_per_s\n";

// Everything the loop needs to continue exactly where it stopped.
struct LoopState {
  LoopPosition at;
  double sum_loss = 0, sum_acc = 0;  // running train loss and accuracy since the last log row
};

nn::CheckpointMeta to_meta(const LoopState& s, int num_points, double seconds) {
  nn::CheckpointMeta m;
  m.step = s.at.step;
  m.values["task"] = "collision";
  m.values["model.num_points"] = std::to_string(num_points);
  m.values["train.epoch"] = std::to_string(s.at.epoch);
  m.values["train.pos"] = std::to_string(s.at.pos);
  m.values["train.best_val"] = exact(s.at.best_val);
  m.values["train.sum_loss"] = exact(s.sum_loss);
  m.values["train.sum_acc"] = exact(s.sum_acc);
  m.values["train.sum_count"] = std::to_string(s.at.sum_count);
  m.values["train.seconds"] = exact(seconds);
  return m;
}

LoopState from_meta(const nn::CheckpointMeta& m, int num_points, const std::string& path) {
  const std::string& points = meta_value(m.values, "model.num_points", path);
  NERP_CHECK(points == std::to_string(num_points),
             path + ": the run was trained with model.num_points " + points + ", the config says " +
                 std::to_string(num_points));
  LoopState s;
  s.at.step = m.step;
  s.at.epoch = static_cast<int>(parse_exact(m.values, "train.epoch", path));
  s.at.pos = static_cast<std::size_t>(parse_exact(m.values, "train.pos", path));
  s.at.best_val = parse_exact(m.values, "train.best_val", path);
  s.sum_loss = parse_exact(m.values, "train.sum_loss", path);
  s.sum_acc = parse_exact(m.values, "train.sum_acc", path);
  s.at.sum_count = static_cast<std::int64_t>(parse_exact(m.values, "train.sum_count", path));
  s.at.train_seconds = parse_exact(m.values, "train.seconds", path);
  return s;
}

void plot(const std::string& csv, const std::string& png) {
  plot_curve_panels(
      csv, png,
      {{"BCE loss", {{"train", "loss", 0}, {"validation", "val_loss", 1}}},
       {"accuracy at the threshold", {{"train", "accuracy", 0}, {"validation", "val_accuracy", 1}}},
       {"validation accuracy by |distance| from contact",
        {{"< 5 mm", "val_acc_near", 3},
         {"5 mm - 2 cm", "val_acc_mid", 1},
         {">= 2 cm", "val_acc_far", 2}}},
       {"validation precision, recall, ROC AUC",
        {{"precision", "val_precision", 0},
         {"recall", "val_recall", 3},
         {"ROC AUC", "val_auc", 2}}}});
}

nlohmann::json metrics_json(const CollisionMetrics& m) {
  return {{"loss", m.loss},
          {"accuracy", m.accuracy},
          {"precision", m.precision},
          {"recall", m.recall},
          {"auc", m.auc},
          {"acc_near_5mm", m.acc_near},
          {"acc_mid", m.acc_mid},
          {"acc_far_2cm", m.acc_far},
          {"pairs", m.pairs},
          {"colliding", m.colliding},
          {"near_pairs", m.near},
          {"mid_pairs", m.mid},
          {"far_pairs", m.far}};
}

}  // namespace

CollisionRunResult train_collision(const CollisionTrainConfig& cfg, const std::string& config_yaml,
                                   const CollisionData& data, const std::string& run_dir,
                                   bool resume, bool show_progress) {
  NERP_CHECK(!data.train.pairs.empty(), "train_collision: no training pairs");
  NERP_CHECK(!cfg.model.gap_feature || data.train.points == nn::kGapCloudPoints,
             "model.gap_feature: the gap column is measured on clouds of " +
                 std::to_string(nn::kGapCloudPoints) +
                 " points (the planner thins to that), but the dataset's clouds have " +
                 std::to_string(data.train.points) + " (datagen.points_per_object)");
  const auto t_start = Clock::now();
  configure_runtime(cfg.threads);
  const fs::path dir(run_dir);
  const std::string metrics_path = (dir / "metrics.csv").string();
  if (!resume) refuse_existing_run(run_dir);
  fs::create_directories(dir / "checkpoints");
  const FolderLock lock(run_dir, "nerp train (collision)");

  Rng root(cfg.seed);
  Rng init = root.split("init");
  const Rng shuffle = root.split("shuffle");
  const Rng input = root.split("input");
  const Rng val_input = root.split("val_input");
  nn::CollisionNet<float> net(cfg.model, init);
  nn::Adagrad<float> optim(net.named_parameters(), cfg.optim);

  LoopState st;
  // A run stopped before its first checkpoint (a full disk, a kill) resumes from step 0: the net
  // starts from the seeded init, so that is the uninterrupted run.
  const std::string ckpt = resume ? latest_checkpoint(run_dir) : std::string();
  const std::string pairs_path = (dir / "pairs.safetensors").string();
  if (resume && ckpt.empty()) {
    NERP_CHECK(fs::exists(dir / "config.yaml"),
               run_dir + ": --resume needs a run folder (config.yaml and checkpoints/), found " +
                   "neither");
    logging::info(run_dir, ": no checkpoint yet, starting from step 0 with its config.yaml");
    if (!fs::exists(pairs_path)) save_pairs(pairs_path, data);
    truncate_metrics(metrics_path, -1, kCsvHeader);
  } else if (resume) {
    st = from_meta(nn::load_checkpoint(ckpt, net, optim), cfg.num_points, ckpt);
    truncate_metrics(metrics_path, st.at.step, kCsvHeader);
    logging::info("resuming ", run_dir, " from step ", st.at.step, " (epoch ", st.at.epoch, ")");
  } else {
    atomic_write((dir / "config.yaml").string(), config_yaml);
    save_pairs(pairs_path, data);
    atomic_write(metrics_path, std::string(kCsvHeader));
  }

  const std::size_t n = data.train.size();
  const std::size_t n_val = cfg.max_val_pairs > 0
                                ? std::min<std::size_t>(data.val.size(), cfg.max_val_pairs)
                                : data.val.size();
  const auto batch = static_cast<std::size_t>(cfg.batch);
  const auto steps_per_epoch = static_cast<std::int64_t>((n + batch - 1) / batch);
  CheckpointRing ring(run_dir, cfg.keep_checkpoints);
  TrainingLoop loop(st.at, steps_per_epoch * cfg.epochs, show_progress);
  // A checkpoint carries the training time so far (resume continues the count); best.safetensors
  // is an output and carries none, so the same config and seed give the same bytes.
  auto save = [&](const std::string& path, bool with_time = true) {
    nn::CheckpointMeta meta = to_meta(st, cfg.num_points, loop.train_seconds());
    if (!with_time) meta.values.erase("train.seconds");
    nn::save_checkpoint(path, net, optim, meta);
  };
  CollisionMetrics last_val;
  bool have_val = false, plot_pending = false;
  auto validate = [&] {
    if (n_val == 0) return;
    const auto logits =
        collision_logits(net, data.val, n_val, cfg.num_points, cfg.batch, val_input);
    last_val = collision_metrics(logits, data.val, cfg.threshold);
    have_val = plot_pending = true;
    if (last_val.loss < st.at.best_val) {
      st.at.best_val = last_val.loss;
      save((dir / "best.safetensors").string(), /*with_time=*/false);
    }
  };
  const double cut = std::log(cfg.threshold / (1 - cfg.threshold));  // sigmoid(x) > t <=> x > cut

  std::vector<std::size_t> order(n);
  Rng epoch_input = input;
  LoopSteps steps;
  // The epoch's order and inputs depend only on the seed, the epoch and the position.
  steps.begin_epoch = [&](int epoch) {
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    Rng epoch_rng = shuffle.split(static_cast<std::uint64_t>(epoch));
    epoch_rng.shuffle(order);
    epoch_input = input.split(static_cast<std::uint64_t>(epoch));
  };
  steps.train_step = [&] {
    std::vector<std::size_t> idx;
    std::vector<std::uint64_t> keys;
    for (std::size_t i = st.at.pos; i < std::min(n, st.at.pos + batch); ++i) {
      idx.push_back(order[i]);
      keys.push_back(i);
    }
    const auto x = collision_batch(data.train, idx, keys, cfg.num_points, epoch_input,
                                   cfg.augment_yaw, cfg.model.gap_feature);
    const MatT<float> y = collision_labels(data.train, idx);  // (B, 1)
    optim.zero_grad();
    const ag::Var<float> logits = net.forward(x);  // (B, 1)
    const ag::Var<float> loss = ag::bce_with_logits(logits, y);
    const double l = loss.item();
    NERP_CHECK(std::isfinite(l), "training diverged: loss is " + fmt(l) + " at step " +
                                     std::to_string(st.at.step + 1));
    std::int64_t right = 0;
    for (Index k = 0; k < y.rows(); ++k) right += (logits.value()(k, 0) > cut) == (y(k, 0) > 0.5f);
    loss.backward();
    optim.step();
    st.sum_loss += l;
    st.sum_acc += static_cast<double>(right) / static_cast<double>(idx.size());
    return idx.size();
  };
  steps.validate = validate;
  steps.write_row = [&](bool validated, double pairs_per_s) {
    const auto count = static_cast<double>(st.at.sum_count);
    std::string row = std::to_string(st.at.step) + "," + std::to_string(st.at.epoch) + "," +
                      fmt(st.sum_loss / count) + "," + fmt(st.sum_acc / count) + ",";
    if (validated && have_val)
      for (double v : {last_val.loss, last_val.accuracy, last_val.precision, last_val.recall,
                       last_val.auc, last_val.acc_near, last_val.acc_mid, last_val.acc_far})
        row += fmt(v) + ",";
    else
      row += ",,,,,,,,";
    row += fmt(cfg.optim.lr) + "," + fmt(pairs_per_s) + "\n";
    append_line(metrics_path, row);
    if (plot_pending) {
      plot(metrics_path, (dir / "curves.png").string());
      plot_pending = false;
    }
    loop.bar().set_postfix(
        "loss " + fmt(st.sum_loss / count) +
        (have_val ? " val " + fmt(last_val.loss) + " acc " + fmt(last_val.accuracy) : ""));
    st.sum_loss = st.sum_acc = 0;
  };
  steps.checkpoint = [&] { ring.save(st.at.step, [&](const std::string& p) { save(p); }); };

  CollisionRunResult result;
  result.interrupted = loop.run(LoopCadence::of(cfg), n, steps);
  loop.finish();
  plot(metrics_path, (dir / "curves.png").string());
  const std::string model_path = (dir / "model.safetensors").string();
  // Every epoch ends with a checkpoint, so a finished run needs only the inference weights.
  if (!result.interrupted) nn::save_weights(net, model_path);
  if (!have_val) validate();
  result.steps = st.at.step;
  result.val = last_val;
  result.train_seconds = loop.train_seconds();
  result.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();

  nlohmann::json run;
  run["task"] = "collision";
  run["nerp_version"] = version_string();
  run["seed"] = cfg.seed;
  run["status"] = result.interrupted ? "interrupted" : "finished";
  run["steps"] = st.at.step;
  run["epochs"] = st.at.epoch;
  run["train_pairs"] = data.train.size();
  run["train_clouds"] = data.train.num_clouds();
  run["val_pairs"] = data.val.size();
  run["val_pairs_evaluated"] = n_val;
  run["parameters"] = net.num_parameters();
  run["num_points"] = cfg.num_points;
  run["threshold"] = cfg.threshold;
  run["threads"] = runtime_threads();
  run["train_seconds"] = result.train_seconds;
  run["dataset"] = data.dataset_dir;
  run["dataset_fingerprint"] = data.dataset_fingerprint;
  run["pairs"] = {{"generated", data.stats.pairs}, {"colliding", data.stats.colliding},
                  {"near", data.stats.by_kind[0]}, {"far", data.stats.by_kind[1]},
                  {"deep", data.stats.by_kind[2]}, {"unreachable_draws", data.stats.unreachable},
                  {"views", data.stats.views},     {"problems", data.stats.problems}};
  if (fs::exists(model_path)) run["model_bytes"] = fs::file_size(model_path);
  run["final_val"] = metrics_json(last_val);
  if (n_val > 0) {
    result.gap_reference = observed_gap_reference(data.val, n_val);
    nlohmann::json g = metrics_json(result.gap_reference.metrics);
    g.erase("loss");
    g["cut_m"] = result.gap_reference.cut;
    run["gap_reference"] = g;
  }
  atomic_write((dir / "run.json").string(), run.dump(2) + "\n");
  return result;
}

}  // namespace nerp::train
