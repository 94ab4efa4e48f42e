#include "plan/plan_settings.h"

namespace nerp::plan {

PlanSettings PlanSettings::load(const std::string& path, const std::vector<std::string>& overrides,
                                Config* resolved) {
  Config cfg = path.empty() ? Config() : Config::load(path);
  for (const std::string& o : overrides) cfg.apply_override(o);
  PlanSettings s;
  s.seed = static_cast<std::uint64_t>(cfg.get_int64("seed", 0, 0));
  s.planner = PlannerConfig::from_config(cfg.section("planner"));
  s.episode = EpisodeParams::from_config(cfg.section("episode"));
  s.teleport = TeleportParams::from_config(cfg.section("teleport"));
  s.executor = cfg.get_string("executor", s.executor, {"teleport", "panda"});
  s.panda = PandaExecutorParams::from_config(cfg.section("panda"));
  cfg.check_unknown_keys();
  if (resolved) *resolved = cfg;
  return s;
}

}  // namespace nerp::plan
