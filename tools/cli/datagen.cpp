// nerp datagen: the synthetic rearrangement dataset (paper IV-D), solved by the model-based
// expert, into HDF5 shards and manifest.json. The work is in sim/datagen_run.h.
#include <cstdio>
#include <thread>

#include "core/distributed.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "datagen_config.h"
#include "sim/datagen_run.h"
#include "subcommands.h"

namespace nerp::cli {

void register_datagen(CLI::App& app) {
  struct Args {
    std::string config, out;
    long long problems = -1, seed = -1;
    int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    bool quiet = false;
    std::vector<std::string> overrides;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "datagen",
      "Generate the rearrangement dataset: random tabletop scenes (scene.*), solved by the "
      "model-based expert (expert.*), observed by the ray-cast RGB-D camera (camera.*) with "
      "oracle segmentation; written as HDF5 shards plus manifest.json into --out.\n"
      "Problem i depends only on the seed and i, so the bytes do not depend on --jobs. An "
      "interrupted run (Ctrl-C, crash) resumes: rerun the same command and finished shards are "
      "kept. Scenes the sampler cannot make are skipped and counted; problems the expert fails "
      "are kept with success = false (training uses the successful ones).");
  c->add_option("--config", a->config,
                "Datagen YAML (e.g. configs/datagen.yaml); default: "
                "built-in defaults");
  c->add_option("--out", a->out, "Dataset folder (created; nothing is written elsewhere)")
      ->required();
  c->add_option("--problems", a->problems, "Problems to generate (overrides 'problems')");
  c->add_option("--seed", a->seed, "Seed (overrides 'seed')");
  c->add_option("--jobs", a->jobs, "Worker threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  c->add_flag("-q,--quiet", a->quiet, "No progress bar");
  c->add_option(
      "overrides", a->overrides,
      "Config overrides key.sub=value, e.g. scene.num_objects=3 datagen.render_scale=0.5");
  c->callback([a] {
    std::vector<std::string> ov = a->overrides;
    if (a->problems != -1) ov.push_back("problems=" + std::to_string(a->problems));
    if (a->seed != -1) ov.push_back("seed=" + std::to_string(a->seed));
    Config cfg;
    const sim::DatagenParams p = load_datagen_config(a->config, ov, &cfg);
    install_interrupt_handler();
    sim::DatagenRunOptions opts;
    opts.out_dir = a->out;
    warn_if_oversubscribed(a->jobs, "--jobs");
    opts.jobs = a->jobs;
    opts.config_dump = cfg.dump();
    opts.progress_bar = !a->quiet && dist::is_root();
    logging::info(version_string(), ": datagen ", p.problems, " problems of ", p.scene.num_objects,
                  " objects, seed ", p.seed, ", ", p.num_shards(), " shards, ", p.camera.width, "x",
                  p.camera.height, " views, ", a->jobs, " jobs",
                  dist::size() > 1 ? " on each of " + std::to_string(dist::size()) + " MPI ranks"
                                   : std::string(),
                  " -> ", a->out);
    const sim::DatagenReport r = sim::run_datagen(p, opts);
    const sim::DatasetManifest& m = r.manifest;
    if (r.interrupted) {
      logging::warn("interrupted: ", m.shards.size(), " of ", m.num_shards,
                    " shards finished; rerun the same command to resume");
      throw CLI::RuntimeError(130);
    }
    if (!dist::is_root()) return;  // rank 0 reports the job
    std::printf(
        "datagen: %lld problems written, %lld skipped (sampler), %lld solved by the expert "
        "(%.1f%%); %lld shards made, %lld reused; %.1f s, %.2f problems/s -> %s/manifest.json\n",
        static_cast<long long>(m.written()), static_cast<long long>(m.skipped()),
        static_cast<long long>(m.successes()),
        m.written() ? 100.0 * m.successes() / m.written() : 0.0,
        static_cast<long long>(r.shards_made), static_cast<long long>(r.shards_reused), r.seconds,
        r.seconds > 0 ? r.problems_attempted / r.seconds : 0.0, a->out.c_str());
  });
}

}  // namespace nerp::cli
