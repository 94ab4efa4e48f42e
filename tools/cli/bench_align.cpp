// nerp bench align: matching accuracy of segmentation + descriptors + Hungarian alignment on
// re-rendered dataset problems, scored against the renderer's instance ids.
#include <cstdio>

#include "core/atomic_file.h"
#include "core/error.h"
#include "graph/segmentation.h"
#include "plan/alignment_report.h"
#include "subcommands.h"

namespace nerp::cli {

void register_bench_align(CLI::App& bench) {
  struct Args {
    plan::AlignBenchOptions opts;
    std::string segmentation = "oracle";
    std::string out;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = bench.add_subcommand(
      "align",
      "Object alignment accuracy (paper IV-A): rebuilds each dataset problem's world at its "
      "initial and target poses, renders both views from the problem's camera, segments them, "
      "aligns the segments by descriptor (Hungarian) and scores the pairing against the "
      "renderer's ids: share of problems with every object matched, per-object accuracy, "
      "segmentation IoU, missed/merged segments, time per problem. Writes nothing unless --out");
  c->add_option("--data", a->opts.data, "Dataset folder written by nerp datagen")->required();
  c->add_option("--segmentation", a->segmentation, "oracle (renderer mask) or pcl")
      ->capture_default_str()
      ->check(CLI::IsMember({"oracle", "pcl"}));
  c->add_option("--noise", a->opts.noise.sigma_const,
                "Depth noise sigma, metres (sim::DepthNoise sigma_const; 0 = none)")
      ->capture_default_str();
  c->add_option("--noise-quad", a->opts.noise.sigma_quad,
                "Depth noise growth, metres per metre^2 of depth (sigma_quad)")
      ->capture_default_str();
  c->add_option("--dropout", a->opts.noise.dropout, "Share of pixels without depth")
      ->capture_default_str();
  c->add_option("--max-cost", a->opts.alignment.max_cost,
                "Pairs whose descriptor distance exceeds this stay unmatched")
      ->capture_default_str();
  c->add_option("--problems", a->opts.problems, "The first N problems of the dataset")
      ->capture_default_str();
  c->add_option("--jobs", a->opts.jobs, "Worker threads")->capture_default_str();
  c->add_option("--seed", a->opts.seed, "Seed of the depth noise")->capture_default_str();
  c->add_option("--out", a->out, "Also write the report (every problem's counts) as JSON here");
  c->add_flag("--quiet", a->quiet, "No progress bar");
  c->callback([a] {
    a->opts.segmentation.method =
        graph::parse_segmentation_method(a->segmentation, "--segmentation");
    a->opts.show_progress = !a->quiet;
    const plan::AlignmentReport r = plan::run_alignment_bench(a->opts);
    std::fputs(plan::format_table(a->opts, r).c_str(), stdout);
    if (!a->out.empty()) atomic_write(a->out, plan::to_json(a->opts, r));
  });
}

}  // namespace nerp::cli
