// nerp bench datagen: datagen speed (rays/s, views/s, problems/s), memory and resolution cost.
#include <cstdio>

#include "datagen_config.h"
#include "sim/datagen_bench.h"
#include "subcommands.h"

namespace nerp::cli {

void register_bench_datagen(CLI::App& bench) {
  struct Args {
    std::string config;
    std::vector<std::string> overrides;
    sim::DatagenBenchOptions opts;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "datagen",
      "Datagen speed on this machine: single-thread rays/s and views/s at the datagen and the "
      "full resolution, problems/s end to end (sampler, expert, views, HDF5 shards) with --jobs "
      "workers, the projected time of the configured dataset, peak memory, bytes per problem, "
      "and the centroid error the lower datagen resolution and the resampling cost");
  c->add_option("--config", a->config, "Datagen YAML (default: built-in defaults)");
  c->add_option("--problems", a->opts.problems, "Problems generated end to end")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  c->add_option("--jobs", a->opts.jobs, "Worker threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  c->add_option("--views", a->opts.views, "Views timed at each resolution")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  c->add_option("--accuracy-scenes", a->opts.accuracy_scenes,
                "Scenes compared at datagen vs full resolution")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  c->add_option("overrides", a->overrides, "Config overrides key.sub=value");
  c->callback([a] {
    const sim::DatagenParams p = load_datagen_config(a->config, a->overrides);
    const sim::DatagenBenchResult r = sim::bench_datagen(p, a->opts);
    std::fputs(sim::format_report(p, a->opts, r).c_str(), stdout);
  });
}

}  // namespace nerp::cli
