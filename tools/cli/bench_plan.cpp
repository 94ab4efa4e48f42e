// nerp bench plan: planning time per NeRP decision (perception included) and its split, on
// generated scenes (or a dataset's problems), with this machine's GEMM peak for scale.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/gemm_bench.h"
#include "core/log.h"
#include "core/runtime.h"
#include "core/stats.h"
#include "plan/nerp_planner.h"
#include "plan/panda_executor.h"
#include "plan/plan_bench.h"
#include "plan/plan_settings.h"
#include "sim/dataset_reader.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

struct Args {
  std::string model, collision, config, data;
  std::vector<int> objects{5, 8};
  int decisions = 20;
  long long seed = -1;
  bool quiet = false;
  std::vector<std::string> overrides;
};

void run_bench(const Args& a) {
  Config resolved;
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov, &resolved);
  NERP_CHECK(a.decisions >= 1, "--decisions must be >= 1, got " + std::to_string(a.decisions));
  if (st.planner.collision == plan::CollisionMode::kNet)
    NERP_CHECK(
        !a.collision.empty(),
        "--collision RUN is required (a collision-net run folder), or planner.collision=none");
  configure_runtime(st.planner.threads);
  const GemmPeak peak = measure_gemm_peak();
  const auto models = plan::ModelBundle::load(
      a.model, st.planner.collision == plan::CollisionMode::kNet ? a.collision : "",
      st.planner.collision_points);
  plan::NerpPlanner planner(st.planner, models->planner_model(), models->collision_model());
  plan::TeleportExecutor teleport(st.teleport);
  // executor=panda: the Panda's feasibility (planner.robot_aware) is then part of every decision.
  std::unique_ptr<plan::PandaExecutor> panda;
  if (st.executor == "panda")
    panda = std::make_unique<plan::PandaExecutor>(st.panda, models->collision_model());
  plan::Executor& executor = panda ? static_cast<plan::Executor&>(*panda) : teleport;
  std::unique_ptr<sim::DatasetReader> data;
  if (!a.data.empty()) {
    data = std::make_unique<sim::DatasetReader>(a.data);
    NERP_CHECK(data->size() > 0, a.data + ": the dataset holds no problems");
  }
  std::printf("%s: bench plan, %s, executor %s, %d thread(s), %d decisions per size, %s\n",
              version_string().c_str(), planner.name().c_str(), executor.name().c_str(),
              runtime_threads(), a.decisions,
              data ? ("problems of " + a.data).c_str() : "generated scenes");
  std::printf("  %s\n  GEMM peak %s\n", st.planner.summary().c_str(), peak.describe().c_str());
  const std::vector<plan::PlanBenchRow> rows =
      plan::bench_plan(st, planner, executor, a.objects, a.decisions, data.get(), a.quiet);
  std::string radii;
  for (const double t : st.episode.thresholds)
    radii += (radii.empty() ? "" : "/") + std::to_string(static_cast<int>(std::lround(1000 * t)));
  std::printf(
      "  objects  decisions  median total (p90)    perception  encoder  proposals  collision  "
      "goal     net pairs/dec  episodes  actions/ep  success@%smm\n",
      radii.c_str());
  for (const plan::PlanBenchRow& r : rows) {
    if (r.total.empty()) {  // no decision: nothing to take a median of
      std::printf("  %7d  no decisions\n", r.objects);
      continue;
    }
    std::string succ;
    for (const int n : r.successes) succ += (succ.empty() ? "" : "/") + std::to_string(n);
    std::printf(
        "  %7d  %9zu  %7.3f s (%6.3f s)  %8.3f s  %6.3f s  %8.3f s  %8.3f s  %6.3f s  %13.0f  %8d  "
        "%10.1f  %s of %d\n",
        r.objects, r.total.size(), median(r.total), quantile(r.total, 0.9), median(r.perception),
        median(r.encoder), median(r.proposals), median(r.collision), median(r.goal), r.net_pairs,
        r.episodes, r.actions / std::max(1, r.episodes), succ.c_str(), r.episodes);
  }
  // The arithmetic limit: a stage's GEMM work at the machine's peak, beside its time.
  std::printf("  arithmetic limit (median GEMM GFLOP per decision / GEMM peak %.1f GFLOP/s):\n",
              peak.gflops);
  for (const plan::PlanBenchRow& r : rows) {
    if (r.total.empty()) continue;
    std::printf("  %7d objects", r.objects);
    const std::vector<
        std::pair<const char*, std::pair<const std::vector<double>*, const std::vector<double>*>>>
        stages = {{"encoder", {&r.encoder_gflop, &r.encoder}},
                  {"proposals", {&r.proposals_gflop, &r.proposals}},
                  {"collision", {&r.collision_gflop, &r.collision}},
                  {"goal", {&r.goal_gflop, &r.goal}}};
    for (const auto& [name, v] : stages) {
      const double gflop = median(*v.first), limit = gflop / peak.gflops, took = median(*v.second);
      std::printf("  %s %.3f GFLOP = %.4f s (%.0f%% of its %.3f s)", name, gflop, limit,
                  took > 0 ? 100.0 * limit / took : 0.0, took);
    }
    std::printf("\n");
  }
}

}  // namespace

void register_bench_plan(CLI::App& bench) {
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "plan",
      "Planning time per NeRP decision (median, with perception) and its split into perception, "
      "encoder, proposals, collision net and goal net, on generated scenes of each --objects "
      "count (or the problems of --data), running whole episodes with the config's executor "
      "(teleport; executor=panda moves every object with the simulated Panda, and with "
      "planner.robot_aware its feasibility tests are timed inside each decision). Also prints "
      "this machine's GEMM peak.");
  c->add_option("--model", a->model, "Core-model run folder")->required();
  c->add_option("--collision", a->collision, "Collision-net run folder");
  c->add_option("--objects", a->objects, "Object counts (2..8)")
      ->delimiter(',')
      ->capture_default_str();
  c->add_option("--decisions", a->decisions, "Decisions timed per object count")
      ->capture_default_str();
  c->add_option("--data", a->data, "Use this dataset's problems instead of generated scenes");
  c->add_option("--config", a->config, "Plan config (default: built-in defaults)");
  c->add_option("--seed", a->seed, "Seed (overrides 'seed')");
  c->add_flag("-q,--quiet", a->quiet, "No progress bar");
  c->add_option("overrides", a->overrides, "Config overrides, e.g. planner.n_rollouts=8");
  c->callback([a] { run_bench(*a); });
}

}  // namespace nerp::cli
