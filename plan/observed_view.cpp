#include "plan/observed_view.h"

#include "core/error.h"

namespace nerp::plan {

graph::ObservedCloud render_view(const sim::World& world, const Eigen::Isometry3d& camera_pose,
                                 const ViewParams& params, Rng* noise_rng) {
  NERP_CHECK(params.render_scale > 0 && params.render_scale <= 1,
             "render_scale must be in (0, 1], got " + std::to_string(params.render_scale));
  const sim::RayCastCamera camera(params.camera.scaled(params.render_scale), camera_pose);
  const sim::PointCloud pc =
      sim::frame_to_cloud(camera.render(world, params.render, noise_rng), /*include_table=*/true);
  graph::ObservedCloud out;
  const Index n = pc.points.rows();
  out.points = pc.points;
  out.rgb = pc.rgb.cast<float>() / 255.0f;
  out.ids.assign(pc.ids.data(), pc.ids.data() + n);
  return out;
}

}  // namespace nerp::plan
