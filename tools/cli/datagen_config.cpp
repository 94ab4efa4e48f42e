#include "datagen_config.h"

namespace nerp::cli {

sim::DatagenParams load_datagen_config(const std::string& path,
                                       const std::vector<std::string>& overrides,
                                       Config* resolved) {
  Config cfg = path.empty() ? Config() : Config::load(path);
  for (const std::string& o : overrides) cfg.apply_override(o);
  const sim::DatagenParams p = sim::DatagenParams::from_config(cfg);
  cfg.check_unknown_keys();
  if (resolved) *resolved = cfg;
  return p;
}

}  // namespace nerp::cli
