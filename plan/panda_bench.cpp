#include "plan/panda_bench.h"

#include <chrono>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "plan/observed_view.h"
#include "plan/perception.h"
#include "sim/camera.h"
#include "sim/scene_sampler.h"

namespace nerp::plan {
namespace {

using Clock = std::chrono::steady_clock;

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

// The node of scene object k in per, or -1 when k was not seen or not matched.
int node_of(const Perceived& per, int k) {
  int node = -1;
  for (int n = 0; n < per.num_nodes(); ++n)
    if (per.node_object[static_cast<std::size_t>(n)] == k) node = n;
  return node;
}

// One execute of object k by delta, timed by the executor's counters.
PandaBenchMove timed_move(PandaExecutor& panda, const TimedPairModel* timed, sim::World& world,
                          const Perceived& per, int node, int k, const Vec3& delta, Rng& rng) {
  Decision d;
  d.node = node;
  d.object = k;
  d.delta = delta;
  ExecutionRequest req;
  req.world_id = k + 1;
  req.delta = d.delta;
  req.decision = &d;
  req.perceived = &per;
  req.node = node;
  Rng exec_rng = rng.split("execute").split(static_cast<std::uint64_t>(k));
  req.rng = &exec_rng;
  const PandaStats s0 = panda.stats();
  const double net0 = timed ? timed->seconds() : 0;
  const auto t0 = Clock::now();
  const ExecutionResult r = panda.execute(world, req);
  PandaBenchMove m;
  m.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const PandaStats& s1 = panda.stats();
  m.steps = static_cast<double>(s1.control_steps - s0.control_steps);
  m.mppi_seconds = s1.mppi_seconds - s0.mppi_seconds;
  m.net_pairs = static_cast<double>(s1.net_pairs - s0.net_pairs);
  m.net_seconds = (timed ? timed->seconds() : 0) - net0;
  m.mode = r.ok ? FailureMode::kNone : r.mode == FailureMode::kNone ? FailureMode::kOther : r.mode;
  m.failure = r.failure;
  return m;
}

}  // namespace

std::vector<float> TimedPairModel::probabilities(const std::vector<CloudPair>& pairs,
                                                 Rng& rng) const {
  const auto t0 = Clock::now();
  std::vector<float> p = inner_.probabilities(pairs, rng);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::lock_guard<std::mutex> lock(mu_);
  seconds_ += s;
  pairs_per_call_.push_back(static_cast<double>(pairs.size()));
  return p;
}

std::vector<PandaBenchMove> bench_panda_moves(const PandaBenchOptions& o, const PlanSettings& st,
                                              PandaExecutor& panda, const TimedPairModel* timed) {
  NERP_CHECK(o.moves >= 1, "--moves must be >= 1, got " + std::to_string(o.moves));
  NERP_CHECK(o.objects >= 2 && o.objects <= 8,
             "--objects: expected 2..8, got " + std::to_string(o.objects));
  sim::SceneSamplerParams sp;
  sp.num_objects = o.objects;
  sp.shapes.scale = o.object_scale;
  sim::SceneSampler sampler(sp);
  const Rng root = Rng(st.seed).split("bench-mppi");
  std::vector<PandaBenchMove> moves;
  int timed_moves = 0, attempts = 0;
  ProgressBar bar("mppi moves", o.moves);
  if (o.quiet) ProgressBar::set_quiet(true);
  for (std::uint64_t i = 0;
       timed_moves < o.moves && attempts < 20 * o.moves && i < 100ULL * o.moves; ++i) {
    Rng rng = root.split(i);
    std::optional<sim::SceneSpec> scene = sampler.sample(rng);
    if (!scene) continue;
    const Eigen::Isometry3d pose = sim::RayCastCamera::sample_pose(st.episode.poses, rng);
    sim::World world = sim::build_world(*scene, scene->initial);
    const PerceivedTarget target = perceive_target(
        render_view(sim::build_world(*scene, scene->target), pose, st.episode.view, nullptr),
        st.episode.perception);
    // Each object of the scene once (re-perceived before every move, as the planner would).
    for (int k = 0; k < scene->size() && timed_moves < o.moves; ++k) {
      const Perceived per = perceive(render_view(world, pose, st.episode.view, nullptr), target,
                                     st.episode.perception);
      const int node = node_of(per, k);
      if (node < 0) continue;  // not seen, or not matched to the target view
      const std::optional<Vec3> delta = free_move(world, k + 1, *scene, rng);
      if (!delta) continue;
      PandaBenchMove m = timed_move(panda, timed, world, per, node, k, *delta, rng);
      if (m.mode != FailureMode::kNone)
        logging::debug("move ", attempts, ": ", m.mode, ": ", m.failure);
      ++attempts;
      if (m.steps > 0) {  // a move that failed before MPPI ran (no grasp, no IK) times nothing
        timed_moves += 1;
        bar.tick();
      }
      moves.push_back(std::move(m));
    }
  }
  bar.finish();
  NERP_CHECK(timed_moves > 0, "bench mppi: no move reached MPPI in " + std::to_string(attempts) +
                                  " attempts (every grasp or IK failed)");
  return moves;
}

}  // namespace nerp::plan
