// nerp eval-nets: how good each core net is at its own job on a dataset's samples
// (train/net_report.h): δ-proposal error on goal moves (dropout off and best of B), storage
// proposals on the table and clear, goal-net AUC on hard negatives, selector top-1 among the
// expert's valid moves. Run it on the validation set (configs/datagen-val.yaml), never to tune
// on the test sets.
#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "plan/model_bundle.h"
#include "subcommands.h"
#include "train/core_train_config.h"
#include "train/net_report.h"

namespace nerp::cli {
namespace {

struct EvalNetsArgs {
  std::string model, data, out, node_position;
  train::NetReportOptions options;
  bool quiet = false;
};

void run_eval_nets(const EvalNetsArgs& a) {
  namespace fs = std::filesystem;
  plan::LoadedCoreModel m = plan::load_core_model(a.model);
  // Samples as the model was trained on them (its data.* section), unless told otherwise.
  train::SampleOptions samples =
      train::CoreTrainConfig::from(Config::load((fs::path(a.model) / "config.yaml").string()))
          .samples;
  if (!a.node_position.empty())
    samples.node_position.kind = a.node_position == "top" ? graph::NodePosition::Kind::kTop
                                                          : graph::NodePosition::Kind::kCentroid;
  const train::NetReport r = train::report_nets(*m.model, a.data, samples, a.options, !a.quiet);
  std::printf("eval-nets: model %s, data %s (%s alignment, %s node positions)\n", a.model.c_str(),
              a.data.c_str(), train::to_string(samples.alignment).c_str(),
              samples.node_position.kind == graph::NodePosition::Kind::kTop ? "top" : "centroid");
  std::fputs(train::format_report(r, a.options).c_str(), stdout);
  if (a.out.empty()) return;
  fs::create_directories(a.out);
  atomic_write((fs::path(a.out) / "nets.json").string(), train::report_json(r, a.options));
  train::plot_report(r, a.options, (fs::path(a.out) / "nets.png").string());
  std::printf("eval-nets: wrote %s/nets.json and nets.png\n", a.out.c_str());
}

}  // namespace

void register_eval_nets(CLI::App& app) {
  auto a = std::make_shared<EvalNetsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval-nets",
      "Measure each core net at its own job on the samples of a dataset (use the validation "
      "set, configs/datagen-val.yaml): delta-proposal xy error on goal moves with dropout off "
      "and best of B dropout proposals, storage proposals on the table and clear of the other "
      "objects, goal-net ROC AUC on hard negatives (delta + eps, 5 mm <= |eps| <= 3 cm), "
      "selector top-1 among the moves the expert could have made. Prints the figures with "
      "their targets; --out also writes nets.json and nets.png (the error distributions).");
  cmd->add_option("--model", a->model, "Core-model folder (nerp train run or nerp export)")
      ->required();
  cmd->add_option("--data", a->data, "Dataset folder written by nerp datagen")->required();
  cmd->add_option("--out", a->out, "Folder for nets.json and nets.png (created)");
  cmd->add_option("--problems", a->options.max_problems, "The first N problems (0 = all)")
      ->capture_default_str();
  cmd->add_option("--proposals", a->options.proposals, "B: dropout proposals per sample")
      ->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "Seed of the dropout masks and hard negatives")
      ->capture_default_str();
  cmd->add_option("--node-position", a->node_position,
                  "Node positions of the samples (default: the model's data.node_position)")
      ->check(CLI::IsMember({"centroid", "top"}));
  cmd->add_flag("--quiet", a->quiet, "No progress bar");
  cmd->callback([a] { run_eval_nets(*a); });
}

}  // namespace nerp::cli
