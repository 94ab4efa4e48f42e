#include "plan/plan_bench.h"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/progress.h"
#include "plan/episode.h"
#include "sim/camera.h"
#include "sim/scene_sampler.h"

namespace nerp::plan {
namespace {

void add_timing(PlanBenchRow& row, const DecisionTiming& t) {
  row.total.push_back(t.total);
  row.perception.push_back(t.perception);
  row.encoder.push_back(t.encoder);
  row.proposals.push_back(t.proposals);
  row.collision.push_back(t.collision);
  row.goal.push_back(t.goal);
  row.encoder_gflop.push_back(t.encoder_gflop);
  row.proposals_gflop.push_back(t.proposals_gflop);
  row.collision_gflop.push_back(t.collision_gflop);
  row.goal_gflop.push_back(t.goal_gflop);
}

// One row: episodes on scenes of k objects until `decisions` decisions were timed.
PlanBenchRow bench_count(const PlanSettings& st, NerpPlanner& planner, Executor& executor, int k,
                         int decisions, sim::DatasetReader* data, bool quiet) {
  NERP_CHECK(k >= 2 && k <= 8, "--objects: expected counts in 2..8, got " + std::to_string(k));
  PlanBenchRow row;
  row.objects = k;
  sim::SceneSamplerParams sp;
  sp.num_objects = k;
  sim::SceneSampler sampler(sp);
  const Rng root = Rng(st.seed).split("bench-plan").split(static_cast<std::uint64_t>(k));
  ProgressBar bar("plan " + std::to_string(k) + " objects", decisions);
  if (quiet) ProgressBar::set_quiet(true);
  const std::int64_t pairs0 = planner.collision_stats().net_pairs;
  int timed = 0;
  std::int64_t pairs_timed = -1;  // net pairs when the last timed decision was made
  for (std::int64_t i = 0; timed < decisions && i < 10 * decisions; ++i) {
    Rng rng = root.split(static_cast<std::uint64_t>(i));
    sim::SceneSpec scene;
    Eigen::Isometry3d pose;
    if (data) {
      const sim::Problem p = data->load(i % data->size());
      scene = p.scene;
      pose = p.observations.at(0).camera_pose;
    } else {
      std::optional<sim::SceneSpec> s = sampler.sample(rng);
      if (!s) continue;
      scene = std::move(*s);
      pose = sim::RayCastCamera::sample_pose(st.episode.poses, rng);
    }
    const EpisodeResult r =
        run_episode(scene, pose, planner, executor, st.episode, rng,
                    [&](const EpisodeStep& s, const Perceived*, const sim::World&) {
                      // The last episode runs to its end (its success counts), but only the
                      // first `decisions` decisions are timed: the bar stops at its total.
                      if (timed >= decisions) return;
                      add_timing(row, s.decision.timing);
                      ++timed;
                      bar.tick();
                      if (timed == decisions) pairs_timed = planner.collision_stats().net_pairs;
                    });
    row.episodes += 1;
    row.successes.resize(r.success.size());
    for (std::size_t t = 0; t < r.success.size(); ++t) row.successes[t] += r.success[t];
    row.actions += r.actions;
  }
  bar.finish();
  if (pairs_timed < 0) pairs_timed = planner.collision_stats().net_pairs;
  row.net_pairs = static_cast<double>(pairs_timed - pairs0) /
                  static_cast<double>(std::max<std::size_t>(1, row.total.size()));
  return row;
}

}  // namespace

std::vector<PlanBenchRow> bench_plan(PlanSettings& st, NerpPlanner& planner, Executor& executor,
                                     const std::vector<int>& objects, int decisions,
                                     sim::DatasetReader* data, bool quiet) {
  NERP_CHECK(decisions >= 1, "--decisions must be >= 1, got " + std::to_string(decisions));
  std::vector<int> counts = objects;
  if (data) {
    NERP_CHECK(data->size() > 0, "bench plan: the dataset holds no problems");
    counts = {data->manifest().num_objects};
    st.episode.view.camera = data->manifest().camera;
    st.episode.view.render_scale = 1.0;
  }
  std::vector<PlanBenchRow> rows;
  for (const int k : counts)
    rows.push_back(bench_count(st, planner, executor, k, decisions, data, quiet));
  return rows;
}

}  // namespace nerp::plan
