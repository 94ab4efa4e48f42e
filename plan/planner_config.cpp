#include "plan/planner_config.h"

#include <cstdio>

namespace nerp::plan {

PlannerConfig PlannerConfig::from_config(const Config& s) {
  PlannerConfig c;
  c.n_rollouts = s.get_int("n_rollouts", c.n_rollouts, 1, 1024);
  c.num_proposals = s.get_int("num_proposals", c.num_proposals, 1, 4096);
  c.stop_tolerance = s.get_double("stop_tolerance", c.stop_tolerance, 0.0, 1.0);
  c.selector = s.get_string("selector", "model", {"model", "random"}) == "model"
                   ? SelectorMode::kModel
                   : SelectorMode::kRandom;
  c.goal = s.get_string("goal", "model", {"model", "random"}) == "model" ? GoalMode::kModel
                                                                         : GoalMode::kRandom;
  c.proposals =
      s.get_string("proposals", "stochastic", {"stochastic", "deterministic"}) == "stochastic"
          ? ProposalMode::kStochastic
          : ProposalMode::kDeterministic;
  c.collision = s.get_string("collision", "net", {"net", "none"}) == "net" ? CollisionMode::kNet
                                                                           : CollisionMode::kNone;
  c.collision_check = s.get_string("collision_check", "best_first", {"all", "best_first"}) == "all"
                          ? CollisionCheck::kAll
                          : CollisionCheck::kBestFirst;
  c.collision_chunk = s.get_int("collision_chunk", c.collision_chunk, 1, 4096);
  c.collision_threshold = s.get_double("collision_threshold", c.collision_threshold, 0.0, 1.0);
  c.collision_margin = s.get_double("collision_margin", c.collision_margin, 0.0, 1.0);
  c.collision_points = s.get_int("collision_points", c.collision_points, 0, 65536);
  c.table_margin = s.get_double("table_margin", c.table_margin, -1.0, 1.0);
  c.resample_tries = s.get_int("resample_tries", c.resample_tries, 1, 100);
  c.placement_k = s.get_int("placement_k", c.placement_k, 1, 4096);
  c.placement_radius = s.get_double("placement_radius", c.placement_radius, 0.0, 10.0);
  c.goal_snap_radius = s.get_double("goal_snap_radius", c.goal_snap_radius, 0.0, 10.0);
  c.skip_nodes_at_goal = s.get_bool("skip_nodes_at_goal", c.skip_nodes_at_goal);
  c.failed_move_radius = s.get_double("failed_move_radius", c.failed_move_radius, 0.0, 10.0);
  c.storage_fallback = s.get_bool("storage_fallback", c.storage_fallback);
  // false / true: off / full, as configs recorded before the grasp level say (the absent key
  // resolves to false, as it did, so their fingerprints hold).
  const std::string aware =
      s.get_string("robot_aware", "false", {"off", "grasp", "full", "false", "true"});
  c.robot_aware = aware == "grasp"                     ? RobotAware::kGrasp
                  : aware == "full" || aware == "true" ? RobotAware::kFull
                                                       : RobotAware::kOff;
  c.storage_candidates = s.get_int("storage_candidates", c.storage_candidates, 1, 65536);
  c.storage_rounds = s.get_int("storage_rounds", c.storage_rounds, 1, 1000);
  // Read only when given, so that resolved eval configs (and their fingerprints) from before
  // the key keep matching: their recorded episodes stay valid for --resume.
  if (s.has("rollout_storage")) c.rollout_storage = s.get_bool("rollout_storage", false);
  c.threads = s.get_int("threads", c.threads, 0, 256);
  return c;
}

std::string PlannerConfig::summary() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "n_rollouts %d, B %d, stop %.1f mm, selector %s, goal %s, proposals %s, "
                "collision %s (%s, eps %.2f)",
                n_rollouts, num_proposals, stop_tolerance * 1000,
                selector == SelectorMode::kModel ? "model" : "random",
                goal == GoalMode::kModel ? "model" : "random",
                proposals == ProposalMode::kStochastic ? "stochastic" : "deterministic",
                collision == CollisionMode::kNet ? "net" : "none",
                collision_check == CollisionCheck::kAll ? "all" : "best_first",
                collision_threshold);
  return buf;
}

const std::vector<std::string>& PaperMode::planner_overrides() {
  static const std::vector<std::string> o{"goal_snap_radius=0", "skip_nodes_at_goal=false",
                                          "failed_move_radius=0", "storage_fallback=false"};
  return o;
}

const std::vector<std::string>& PaperMode::episode_overrides() {
  static const std::vector<std::string> o{"perception.node_position=centroid",
                                          "perception.registration.enabled=false"};
  return o;
}

}  // namespace nerp::plan
