#pragma once
// `nerp bench plan` as a library function: the planning time per NeRP decision (perception
// included) and its split (perception, encoder, proposals, collision net, goal net), timed over
// whole episodes (the executor given: teleport or the Panda) on generated scenes of each object
// count, or on a dataset's problems.
// tools/cli/bench_plan.cpp loads the models and prints the table.
#include <cstdint>
#include <vector>

#include "plan/nerp_planner.h"
#include "plan/plan_settings.h"
#include "plan/policy.h"
#include "sim/dataset_reader.h"

namespace nerp::plan {

struct PlanBenchRow {
  int objects = 0, episodes = 0;
  std::vector<int> successes;  // per success threshold, over the episodes
  double actions = 0;          // summed over episodes
  // (decisions) seconds per decision: the whole decision and its parts (DecisionTiming).
  std::vector<double> total, perception, encoder, proposals, collision, goal;
  // (decisions) GEMM GFLOP per decision of the network stages (DecisionTiming's *_gflop).
  std::vector<double> encoder_gflop, proposals_gflop, collision_gflop, goal_gflop;
  double net_pairs = 0;  // u_ξ pairs per decision
};

// Episodes until `decisions` decisions were timed (at most 10 * decisions scenes) for each
// count in `objects` (2..8), each scene i from Rng(settings.seed).split("bench-plan").split(k)
// .split(i); with data, its problems in order (i mod size) and its camera poses, and one row of
// data's object count. settings.episode.view takes data's camera as rendered.
// throws: nerp::Error for decisions < 1, a count outside 2..8, or an empty dataset.
std::vector<PlanBenchRow> bench_plan(PlanSettings& settings, NerpPlanner& planner,
                                     Executor& executor, const std::vector<int>& objects,
                                     int decisions, sim::DatasetReader* data, bool quiet);

}  // namespace nerp::plan
