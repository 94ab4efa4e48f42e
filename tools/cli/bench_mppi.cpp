// nerp bench mppi: the Panda executor's MPPI control-step latency at the configured K and T with
// the collision net u_ξ in the loop, on sampled 5-object scenes: every move is a goal move of
// one perceived object (its observed p_T - p_t), carried out by plan::PandaExecutor (grasp, MPPI
// to each waypoint, place). Prints ms per control step and steps/s (target: >= 10), the net
// pairs a step scores, how much of a step is u_ξ, and this machine's GEMM peak.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>

#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "plan/model_bundle.h"
#include "plan/observed_view.h"
#include "plan/panda_executor.h"
#include "plan/perception.h"
#include "plan/plan_settings.h"
#include "sim/scene_sampler.h"
#include "subcommands.h"
#include "train/train_step_bench.h"

namespace nerp::cli {
namespace {
using Clock = std::chrono::steady_clock;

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

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Forwards to u_ξ and counts what it is asked: calls, pairs per call, seconds inside.
class TimedPairModel : public plan::PairCollisionModel {
 public:
  explicit TimedPairModel(const plan::PairCollisionModel& inner) : inner_(inner) {}
  std::vector<float> probabilities(const std::vector<plan::CloudPair>& pairs,
                                   Rng& rng) const override {
    const auto t0 = Clock::now();
    std::vector<float> p = inner_.probabilities(pairs, rng);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(mu_);
    seconds_ += s;
    pairs_per_call_.push_back(static_cast<double>(pairs.size()));
    return p;
  }
  int input_points() const override { return inner_.input_points(); }
  double seconds() const { return seconds_; }
  const std::vector<double>& pairs_per_call() const { return pairs_per_call_; }

 private:
  const plan::PairCollisionModel& inner_;
  mutable std::mutex mu_;
  mutable double seconds_ = 0;
  mutable std::vector<double> pairs_per_call_;
};

// A translation (z = 0) that puts World object `id` at a random collision-free spot on the
// table, checked on the true world (and the world restored), or nullopt after 200 tries.
std::optional<Vec3> free_move(sim::World& world, int id, const sim::SceneSpec& scene, Rng& rng) {
  const Eigen::Isometry3d start = world.pose(id);
  std::optional<Vec3> out;
  for (int t = 0; t < 200 && !out; ++t) {
    const double x = rng.uniform(-0.4, 0.4) * scene.table.size_x;
    const double y = rng.uniform(-0.4, 0.4) * scene.table.size_y;
    Eigen::Isometry3d moved = start;
    moved.translation().head<2>() = Eigen::Vector2d(x, y);
    if ((moved.translation() - start.translation()).norm() < 0.1) continue;  // a real carry
    world.set_pose(id, moved);
    if (world.on_table(id, 0.01) && world.colliding_with(id, 0.02).empty())
      out = (moved.translation() - start.translation()).cast<float>();
  }
  world.set_pose(id, start);
  return out;
}

struct Move {  // one execute, as differences of the executor's counters
  double steps = 0, mppi_seconds = 0, net_pairs = 0, net_seconds = 0, wall = 0;
  plan::FailureMode mode = plan::FailureMode::kNone;  // kNone = executed
  std::string failure;
};

void run_bench(const Args& a) {
  NERP_CHECK(a.moves >= 1, "--moves must be >= 1, got " + std::to_string(a.moves));
  NERP_CHECK(a.objects >= 2 && a.objects <= 8,
             "--objects: expected 2..8, got " + std::to_string(a.objects));
  std::vector<std::string> ov = a.overrides;
  if (a.seed >= 0) ov.push_back("seed=" + std::to_string(a.seed));
  plan::PlanSettings st = plan::PlanSettings::load(a.config, ov);
  configure_runtime(st.planner.threads);
  const double peak = train::measure_gemm_gflops(1600, 512, 512, 15);

  std::optional<plan::LoadedCollisionNet> net;
  std::unique_ptr<plan::CollisionNetPairModel> pairs;
  std::unique_ptr<TimedPairModel> timed;
  if (a.collision != "none") {
    net = plan::load_collision_net(a.collision);
    const int points =
        st.planner.collision_points > 0 ? st.planner.collision_points : net->num_points;
    pairs = std::make_unique<plan::CollisionNetPairModel>(*net->net, points);
    timed = std::make_unique<TimedPairModel>(*pairs);
  }
  st.panda.record_frames = false;
  plan::PandaExecutor panda(st.panda, timed.get());
  std::printf(
      "%s: bench mppi, Panda executor, %d thread(s), %d moves to random free spots on %d-object "
      "scenes (object scale %.2f), u_xi %s\n",
      version_string().c_str(), runtime_threads(), a.moves, a.objects, a.object_scale,
      a.collision == "none" ? "off" : a.collision.c_str());
  std::printf("  %s\n  GEMM peak %.1f GFLOP/s (Eigen float 1600x512x512, same threads, median)\n",
              st.panda.mppi.summary().c_str(), peak);

  sim::SceneSamplerParams sp;
  sp.num_objects = a.objects;
  sp.shapes.scale = a.object_scale;
  sim::SceneSampler sampler(sp);
  const Rng root = Rng(st.seed).split("bench-mppi");
  std::vector<Move> moves;
  int timed_moves = 0, attempts = 0;
  ProgressBar bar("mppi moves", a.moves);
  if (a.quiet) ProgressBar::set_quiet(true);
  for (std::uint64_t i = 0;
       timed_moves < a.moves && attempts < 20 * a.moves && i < 100ULL * a.moves; ++i) {
    Rng rng = root.split(i);
    std::optional<sim::SceneSpec> scene = sampler.sample(rng);
    if (!scene) continue;
    const Eigen::Isometry3d pose = sim::RayCastCamera::sample_pose(st.episode.poses, rng);
    sim::World world = sim::build_world(*scene, scene->initial);
    const plan::PerceivedTarget target = plan::perceive_target(
        plan::render_view(sim::build_world(*scene, scene->target), pose, st.episode.view, nullptr),
        st.episode.perception);
    // Each object of the scene once (re-perceived before every move, as the planner would).
    for (int k = 0; k < scene->size() && timed_moves < a.moves; ++k) {
      const plan::Perceived per = plan::perceive(
          plan::render_view(world, pose, st.episode.view, nullptr), target, st.episode.perception);
      int node = -1;
      for (int n = 0; n < per.num_nodes(); ++n)
        if (per.node_object[static_cast<std::size_t>(n)] == k) node = n;
      if (node < 0) continue;  // not seen, or not matched to the target view
      // The goal is occupied at the start (the sampler deranges the objects), so each move goes
      // to a random free spot instead: the same motions (grasp, carry past the others, place).
      const std::optional<Vec3> delta = free_move(world, k + 1, *scene, rng);
      if (!delta) continue;
      plan::Decision d;
      d.node = node;
      d.object = k;
      d.delta = *delta;
      plan::ExecutionRequest req;
      req.world_id = k + 1;
      req.delta = d.delta;
      req.decision = &d;
      req.perceived = &per;
      req.node = node;
      Rng exec_rng = rng.split("execute").split(static_cast<std::uint64_t>(k));
      req.rng = &exec_rng;
      const plan::PandaStats s0 = panda.stats();
      const double net0 = timed ? timed->seconds() : 0;
      const auto t0 = Clock::now();
      const plan::ExecutionResult r = panda.execute(world, req);
      Move m;
      m.wall = std::chrono::duration<double>(Clock::now() - t0).count();
      const plan::PandaStats& s1 = panda.stats();
      m.steps = static_cast<double>(s1.control_steps - s0.control_steps);
      m.mppi_seconds = s1.mppi_seconds - s0.mppi_seconds;
      m.net_pairs = static_cast<double>(s1.net_pairs - s0.net_pairs);
      m.net_seconds = (timed ? timed->seconds() : 0) - net0;
      m.mode = r.ok                                 ? plan::FailureMode::kNone
               : r.mode == plan::FailureMode::kNone ? plan::FailureMode::kOther
                                                    : r.mode;
      m.failure = r.failure;
      if (!r.ok) logging::debug("move ", attempts, ": ", m.mode, ": ", r.failure);
      ++attempts;
      if (m.steps > 0) {  // a move that failed before MPPI ran (no grasp, no IK) times nothing
        timed_moves += 1;
        bar.tick();
      }
      moves.push_back(m);
    }
  }
  bar.finish();
  NERP_CHECK(timed_moves > 0, "bench mppi: no move reached MPPI in " + std::to_string(attempts) +
                                  " attempts (every grasp or IK failed)");

  double steps = 0, mppi = 0, net_pairs = 0, net_s = 0, wall = 0;
  std::vector<double> ms_per_step, pairs_per_step;
  std::map<std::string, int> modes;
  for (const Move& m : moves) {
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
      median(ms_per_step), mean_ms, mean_ms > 0 ? 1000 / mean_ms : 0.0,
      mean_ms > 0 && mean_ms <= 100 ? "met" : "NOT met");
  std::printf("  net pairs per control step: median %.1f (of the per-move means), mean %.1f\n",
              median(pairs_per_step), steps > 0 ? net_pairs / steps : 0.0);
  if (timed) {
    const std::vector<double>& calls = timed->pairs_per_call();
    std::printf(
        "  u_xi: %zu calls (%.2f per control step), median %.0f pairs per call; split of a step: "
        "u_xi %.2f ms (%.0f%%), rest of MPPI (rollouts, arm/scene distances, weighting) %.2f ms\n",
        calls.size(), steps > 0 ? static_cast<double>(calls.size()) / steps : 0.0, median(calls),
        steps > 0 ? 1000 * net_s / steps : 0.0, mppi > 0 ? 100 * net_s / mppi : 0.0,
        steps > 0 ? 1000 * (mppi - net_s) / steps : 0.0);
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
