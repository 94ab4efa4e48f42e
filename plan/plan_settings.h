#pragma once
// A whole plan config (configs/plan/nerp.yaml): the seed and the planner, episode and executor
// sections, each read by its own struct. Apart from plan/planner_config.h so that the planner's
// users do not compile the executors' headers.
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"
#include "plan/episode.h"
#include "plan/panda_params.h"
#include "plan/planner_config.h"
#include "plan/teleport_executor.h"

namespace nerp::plan {

// A whole plan config (configs/plan/nerp.yaml): seed, planner, episode, teleport and panda
// sections.
struct PlanSettings {
  std::uint64_t seed = 0;
  PlannerConfig planner;
  EpisodeParams episode;
  TeleportParams teleport;
  std::string executor = "teleport";  // teleport | panda
  PandaExecutorParams panda;

  // path empty: built-in defaults. overrides "key.sub=value" are applied after the file; then
  // every key is checked (unknown keys are errors). resolved: the config as read (for logs).
  //   throws: nerp::Error naming the file and key of the first problem.
  static PlanSettings load(const std::string& path, const std::vector<std::string>& overrides,
                           Config* resolved = nullptr);
};

}  // namespace nerp::plan
