// nerp bench collision: the collision net's no-grad forward speed at the planner's batch size.
#include <cstdio>

#include "subcommands.h"
#include "train/collision_bench.h"

namespace nerp::cli {

void register_bench_collision(CLI::App& bench) {
  auto o = std::make_shared<train::CollisionBenchOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "collision",
      "Collision net u_xi inference as the planner runs it (B x (N-1) pairs per rollout step, "
      "no gradients): median ms per batch for the inputs (union, subsample, NormalizeScale) and "
      "the forward, pairs/s, for each --num-points; checks that no graph is recorded");
  cmd->add_option("--batch", o->batch, "Pairs per forward")->capture_default_str();
  cmd->add_option("--num-points", o->num_points, "Points the net sees (one row each)")
      ->capture_default_str();
  cmd->add_option("--points-per-cloud", o->cloud_points, "Points per observed cloud")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--reps", o->reps, "Timed batches")->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "Untimed batches")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the clouds and init")->capture_default_str();
  cmd->callback([o] {
    std::fputs(train::format_collision_bench(*o, train::bench_collision_forward(*o)).c_str(),
               stdout);
  });
}

}  // namespace nerp::cli
