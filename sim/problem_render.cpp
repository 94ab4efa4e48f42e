#include "sim/problem_render.h"

#include <filesystem>

#include "core/error.h"
#include "sim/ply_writer.h"
#include "sim/problem_pictures.h"

namespace nerp::sim {
namespace fs = std::filesystem;

CameraIntrinsics upscaled(const CameraIntrinsics& c, int k) {
  NERP_CHECK(k >= 1, "upscale: expected >= 1, got " + std::to_string(k));
  CameraIntrinsics u = c;
  u.width = c.width * k;
  u.height = c.height * k;
  u.fx = c.fx * k;
  u.fy = c.fy * k;
  // Pixel centres: the inverse of CameraIntrinsics::scaled.
  u.cx = (c.cx + 0.5) * k - 0.5;
  u.cy = (c.cy + 0.5) * k - 0.5;
  return u;
}

std::vector<std::string> render_problem(const Problem& pr, const RenderProblemOptions& opts,
                                        const std::string& out_dir) {
  fs::create_directories(out_dir);
  std::vector<std::string> files;
  const CameraIntrinsics cam = upscaled(opts.camera, opts.upscale);
  auto path = [&](const std::string& name) {
    files.push_back(name);
    return (fs::path(out_dir) / name).string();
  };
  auto clouds = [&](const Observation& o, const std::string& name) {
    std::vector<std::int32_t> ids;
    const Eigen::Index p = o.num_objects() > 0 ? o.xyz.rows() / o.num_objects() : 0;
    for (int j = 0; j < o.num_objects(); ++j)
      ids.insert(ids.end(), static_cast<std::size_t>(p),
                 o.instance_ids[static_cast<std::size_t>(j)]);
    write_ply(path(name), o.xyz, o.rgb, ids);
  };
  NERP_CHECK(pr.observations.size() >= 2,
             "render_problem: problem " + std::to_string(pr.index) + " has no observations");
  for (int v = 0; v < 2; ++v) {
    const std::string what = v == 0 ? "initial" : "target";
    const World w = build_world(pr.scene, v == 0 ? pr.scene.initial : pr.scene.target);
    const RayCastCamera camera(cam, pr.observations[static_cast<std::size_t>(v)].camera_pose);
    const std::string prefix = (fs::path(out_dir) / what).string();
    write_frame_pngs(camera.render(w), prefix);
    for (const char* kind : {"_rgb.png", "_depth.png", "_mask.png"}) files.push_back(what + kind);
    clouds(pr.observations[static_cast<std::size_t>(v)], what + "_clouds.ply");
    if (opts.frames) {
      RenderParams params;
      params.noise = opts.noise;
      Rng noise_rng = Rng(opts.noise_seed)
                          .split(static_cast<std::uint64_t>(pr.index))
                          .split(static_cast<std::uint64_t>(v));
      FrameWriteOptions fo = opts.frame;
      fo.base_from_camera = camera.pose();
      write_frame_folder((fs::path(out_dir) / what).string(), camera.render(w, params, &noise_rng),
                         fo);
      for (const char* f : {"/color.png", "/depth.png", "/camera.json"}) files.push_back(what + f);
    }
  }
  if (opts.all_steps)
    for (std::size_t v = 2; v < pr.observations.size(); ++v)
      clouds(pr.observations[v], "step" + std::to_string(v - 1) + "_clouds.ply");
  write_top_down_png(pr, path("top_down.png"));
  return files;
}

}  // namespace nerp::sim
