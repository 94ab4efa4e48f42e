// nerp render: pictures of one dataset problem (views, clouds, the expert's moves from above).
#include <cstdio>

#include "sim/dataset_reader.h"
#include "sim/problem_render.h"
#include "subcommands.h"

namespace nerp::cli {

void register_render(CLI::App& app) {
  struct Args {
    std::string data, out;
    long long problem = 0;
    int upscale = 0;
    bool all_steps = false;
    bool frames = false;
    double depth_scale = 0.00025;
    std::vector<double> noise;
    unsigned long long seed = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "render",
      "Pictures of one problem of a dataset written by 'nerp datagen': initial_/target_ "
      "{rgb,depth,mask}.png re-rendered from the stored camera poses, initial_/target_clouds.ply "
      "(the stored segmented object clouds, table frame, with instance ids), and top_down.png "
      "(initial vs target arrangement with the expert's moves: goal moves green, storage moves "
      "orange).");
  c->add_option("--data", a->data, "Dataset folder (with manifest.json)")->required();
  c->add_option("--problem", a->problem,
                "Which stored problem, 0-based (skipped generator indices are not stored)")
      ->capture_default_str();
  c->add_option("--out", a->out, "Folder for the pictures (created)")->required();
  c->add_option("--upscale", a->upscale,
                "Render the PNGs this many times the dataset's resolution (0: at least 640 wide)")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  c->add_flag("--all-steps", a->all_steps, "Also write the clouds seen after every expert step");
  c->add_flag("--frames", a->frames,
              "Also write initial/ and target/ as camera frame folders (color.png, 16-bit "
              "depth.png, camera.json with T_base_camera = the view's pose in the table frame): "
              "what `nerp plan --current/--target` reads from a real camera");
  c->add_option("--depth-scale", a->depth_scale,
                "With --frames: metres per depth.png unit, the quantisation step (0.00025 is an "
                "L515's, 0.001 a D400's)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.1));
  c->add_option("--noise", a->noise,
                "With --frames: depth noise SIGMA_CONST SIGMA_QUAD (metres, metres per m^2 of "
                "depth), e.g. --noise 0.001 0.002; default none")
      ->expected(2)
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--seed", a->seed, "With --noise: seed of the noise draws")->capture_default_str();
  c->callback([a] {
    sim::DatasetReader data(a->data);
    const sim::Problem p = data.load(a->problem);
    sim::RenderProblemOptions o;
    o.camera = data.manifest().camera;
    o.upscale =
        a->upscale > 0 ? a->upscale : std::max(1, (640 + o.camera.width - 1) / o.camera.width);
    o.all_steps = a->all_steps;
    o.frames = a->frames;
    o.frame.depth_scale = a->depth_scale;
    if (!a->noise.empty()) {
      o.noise.sigma_const = a->noise[0];
      o.noise.sigma_quad = a->noise[1];
    }
    o.noise_seed = a->seed;
    const std::vector<std::string> files = sim::render_problem(p, o, a->out);
    std::printf("render: problem %lld (generator index %lld, %zu expert moves, %s) -> %s:\n",
                a->problem, static_cast<long long>(p.index), p.steps.size(),
                p.success ? "solved" : "expert failed", a->out.c_str());
    for (const std::string& f : files) std::printf("  %s\n", f.c_str());
  });
}

}  // namespace nerp::cli
