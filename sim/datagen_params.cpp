#include "sim/datagen_params.h"

#include <cmath>

#include "core/error.h"
#include "sim/camera.h"

namespace nerp::sim {
std::int64_t DatagenParams::num_shards() const {
  return (problems + problems_per_shard - 1) / problems_per_shard;
}

DatagenParams DatagenParams::from_config(const Config& root) {
  DatagenParams p;
  p.seed = static_cast<std::uint64_t>(root.get_int64("seed", 0, 0));
  p.problems = root.get_int64("problems", 7000, 1, 100'000'000);
  if (root.has("split")) p.split = root.get_string("split", "", {"train", "validation", "test"});

  const Config dg = root.section("datagen");
  p.problems_per_shard = dg.get_int("problems_per_shard", 250, 1, 100'000);
  p.points_per_object = dg.get_int("points_per_object", 256, 1, 65'536);
  p.new_pose_per_observation = dg.get_bool("new_pose_per_observation", false);
  p.families = dg.get_string("families", "train", {"train", "held_out"});
  const double render_scale = dg.get_double("render_scale", 0.5, 0.05, 1.0);

  const Config obj = root.section("objects");
  const FamilySplit split = FamilySplit::from_names(
      obj.get_string_list("train_families", {"box", "cylinder", "ellipsoid", "bowl", "mug"}),
      obj.get_string_list("held_out_families", {"cone", "bottle", "irregular"}),
      where(root.file(), "objects"));
  p.scene.shapes.scale = obj.get_double("scale", 1.0, 1e-3, 100);
  p.scene.families = p.families == "train" ? split.train : split.held_out;
  NERP_CHECK(!p.scene.families.empty(),
             where(root.file(), "datagen.families") + ": the held_out family list is empty");

  const Config sc = root.section("scene");
  p.scene.num_objects = sc.get_int("num_objects", 5, 2, 8);
  p.scene.table_size_x = read_range(sc, "table_size_x", {0.6, 0.9}, 1e-3, 100);
  p.scene.table_size_y = read_range(sc, "table_size_y", {0.45, 0.7}, 1e-3, 100);
  p.scene.table_thickness = sc.get_double("table_thickness", 0.04, 1e-4, 10);
  p.scene.min_gap = sc.get_double("min_gap", 0.01, 0, 1);
  p.scene.edge_margin = sc.get_double("edge_margin", 0.01, 0, 1);
  p.scene.random_target_yaw = sc.get_bool("random_target_yaw", false);
  p.scene.placement_attempts = sc.get_int("placement_attempts", 200, 1, 1'000'000);
  p.scene.layout_attempts = sc.get_int("layout_attempts", 20, 1, 1'000'000);
  p.scene.target_attempts = sc.get_int("target_attempts", 50, 1, 1'000'000);
  // Read only when given, so that datasets made before the key keep their recorded config
  // (their --resume and the shards' bytes do not change).
  if (sc.has("target_layout") &&
      sc.get_string("target_layout", "derangement", {"derangement", "sort"}) == "sort")
    p.scene.target_layout = TargetLayout::kSort;

  const Config ex = root.section("expert");
  p.expert.max_steps = ex.get_int("max_steps", 0, 0, 10'000);
  p.expert.storage_gap = ex.get_double("storage_gap", 0.01, 0, 1);
  p.expert.edge_margin = ex.get_double("edge_margin", 0.01, 0, 1);
  p.expert.storage_attempts = ex.get_int("storage_attempts", 200, 1, 1'000'000);
  p.expert.reselect_each_step = ex.get_bool("reselect_each_step", false);

  const Config cam = root.section("camera");
  p.full_camera = CameraIntrinsics::from_config(cam, CameraIntrinsics{});
  p.camera = p.full_camera.scaled(render_scale);
  p.camera_poses = CameraPoseRanges::from_config(cam, CameraPoseRanges{});
  p.render.noise = DepthNoise::from_config(cam.section("noise"));

  // The remaining checks (objects that cannot fit on the largest table, ...) live with the
  // sampler; they name the key but not the file, so the file is added here.
  try {
    p.scene.validate();
  } catch (const Error& e) {
    throw Error(where(root.file(), e.what()));
  }
  return p;
}

}  // namespace nerp::sim
