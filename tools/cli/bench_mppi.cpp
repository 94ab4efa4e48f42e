// nerp bench mppi: the Panda executor's MPPI control-step latency at the configured K and T with
// the collision net u_ξ in the loop, on sampled 5-object scenes: every move is a goal move of
// one perceived object (its observed p_T - p_t), carried out by plan::PandaExecutor (grasp, MPPI
// to each waypoint, place). Prints ms per control step and steps/s (target: >= 10), the net
// pairs a step scores, how much of a step is u_ξ, and this machine's GEMM peak.
#include <algorithm>
#include <cstdio>
#include <map>

#include "core/gemm_bench.h"
#include "core/log.h"
#include "core/runtime.h"
#include "core/stats.h"
#include "plan/model_bundle.h"
#include "plan/panda_bench.h"
#include "plan/panda_executor.h"
#include "plan/plan_settings.h"
#include "subcommands.h"

namespace nerp::cli {
namespace {

struct Args {
  std::string collision = "models/default/collision", config;
  int objects = 5;
  int moves = 10;
  // Object sizes relative to the datasets' (~4-16 cm): the 8 cm gripper cannot hold most of
  // the larger ones, and a move without a grasp times no control step.
  double object_scale = 0.6;
  long long seed = -1;
  bool quiet = false, verbose = false;
  std::vector<std::string> overrides;
};

void run_bench(const Args& a) {
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov);
  configure_runtime(st.planner.threads);
  const GemmPeak peak = measure_gemm_peak();

  std::optional<plan::LoadedCollisionNet> net;
  std::unique_ptr<plan::CollisionNetPairModel> pairs;
  std::unique_ptr<plan::TimedPairModel> timed;
  if (a.collision != "none") {
    net = plan::load_collision_net(a.collision);
    const int points =
        st.planner.collision_points > 0 ? st.planner.collision_points : net->num_points;
    pairs = std::make_unique<plan::CollisionNetPairModel>(*net->net, points);
    timed = std::make_unique<plan::TimedPairModel>(*pairs);
  }
  st.panda.record_frames = false;
  plan::PandaExecutor panda(st.panda, timed.get());
  std::printf(
      "%s: bench mppi, Panda executor, %d thread(s), %d moves to random free spots on %d-object "
      "scenes (object scale %.2f), u_xi %s\n",
      version_string().c_str(), runtime_threads(), a.moves, a.objects, a.object_scale,
      a.collision == "none" ? "off" : a.collision.c_str());
  std::printf("  %s\n  GEMM peak %s\n", st.panda.mppi.summary().c_str(), peak.describe().c_str());

  plan::PandaBenchOptions o;
  o.objects = a.objects;
  o.moves = a.moves;
  o.object_scale = a.object_scale;
  o.quiet = a.quiet;
  const std::vector<plan::PandaBenchMove> moves =
      plan::bench_panda_moves(o, st, panda, timed.get());
  const int timed_moves = static_cast<int>(std::count_if(
      moves.begin(), moves.end(), [](const plan::PandaBenchMove& m) { return m.steps > 0; }));

  double steps = 0, mppi = 0, net_pairs = 0, net_s = 0, wall = 0;
  std::vector<double> ms_per_step, pairs_per_step;
  std::map<std::string, int> modes;
  for (const plan::PandaBenchMove& m : moves) {
    steps += m.steps;
    mppi += m.mppi_seconds;
    net_pairs += m.net_pairs;
    net_s += m.net_seconds;
    wall += m.wall;
    modes[m.mode == plan::FailureMode::kNone ? "executed" : plan::to_string(m.mode)] += 1;
    if (m.steps > 0) {
      ms_per_step.push_back(1000 * m.mppi_seconds / m.steps);
      pairs_per_step.push_back(m.net_pairs / m.steps);
    }
  }
  const double mean_ms = steps > 0 ? 1000 * mppi / steps : 0;
  std::string outcome;
  for (const auto& [mode, n] : modes)
    outcome += (outcome.empty() ? "" : ", ") + mode + " " + std::to_string(n);
  std::printf(
      "  moves %zu (%s), %d of them ran MPPI; %.0f control steps, %.1f s wall in execute (%.2f s "
      "per move)\n",
      moves.size(), outcome.c_str(), timed_moves, steps, wall,
      wall / static_cast<double>(moves.size()));
  std::printf(
      "  control step: median %.2f ms (of the per-move means), mean %.2f ms -> %.1f steps/s "
      "(target >= 10: %s)\n",
      ms_per_step.empty() ? 0.0 : median(ms_per_step), mean_ms, mean_ms > 0 ? 1000 / mean_ms : 0.0,
      mean_ms > 0 && mean_ms <= 100 ? "met" : "NOT met");
  std::printf("  net pairs per control step: median %.1f (of the per-move means), mean %.1f\n",
              pairs_per_step.empty() ? 0.0 : median(pairs_per_step),
              steps > 0 ? net_pairs / steps : 0.0);
  if (timed) {
    const std::vector<double>& calls = timed->pairs_per_call();
    std::printf(
        "  u_xi: %zu calls (%.2f per control step), median %.0f pairs per call; split of a step: "
        "u_xi %.2f ms (%.0f%%), rest of MPPI (rollouts, arm/scene distances, weighting) %.2f ms\n",
        calls.size(), steps > 0 ? static_cast<double>(calls.size()) / steps : 0.0,
        calls.empty() ? 0.0 : median(calls), steps > 0 ? 1000 * net_s / steps : 0.0,
        mppi > 0 ? 100 * net_s / mppi : 0.0, steps > 0 ? 1000 * (mppi - net_s) / steps : 0.0);
  }
}

}  // namespace

void register_bench_mppi(CLI::App& bench) {
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "mppi",
      "Control-step latency of the Panda executor's MPPI (median and mean ms per step, steps/s; "
      "target >= 10) at the plan config's panda.mppi K and T, with the collision net in the loop, "
      "on sampled scenes: each move is a goal move of one perceived object, grasped, carried and "
      "placed. Also prints the net pairs per step, u_xi's share of a step and the GEMM peak.");
  c->add_option("--collision", a->collision, "Collision-net run folder, or none")
      ->capture_default_str();
  c->add_option("--objects", a->objects, "Objects per scene (2..8)")->capture_default_str();
  c->add_option("--moves", a->moves, "Moves that run MPPI to time")->capture_default_str();
  c->add_option("--object-scale", a->object_scale,
                "Object size relative to the datasets' (the gripper opens 8 cm)")
      ->capture_default_str();
  c->add_option("--config", a->config,
                "Plan config with a panda section (default: built-in defaults)");
  c->add_option("--seed", a->seed, "Seed (overrides 'seed')");
  c->add_flag("-q,--quiet", a->quiet, "No progress bar");
  c->add_flag("-v,--verbose", a->verbose, "Log every failed move's reason");
  c->add_option("overrides", a->overrides, "Config overrides, e.g. panda.mppi.samples=32");
  c->callback([a] {
    if (a->verbose) logging::set_level(logging::Level::kDebug);
    run_bench(*a);
  });
}

}  // namespace nerp::cli
