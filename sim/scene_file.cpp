#include "sim/scene_file.h"

#include <numbers>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "core/rng.h"
#include "sim/camera.h"
#include "sim/shape.h"
#include "sim/world.h"

namespace nerp::sim {
namespace {

PlanarPose pose_from(const Config& o, const std::string& key) {
  const std::vector<double> v = o.require_double_list(key);
  NERP_CHECK(v.size() == 3, where(o.file(), o.path() + "." + key) +
                                ": expected [x, y, yaw_deg], got " + std::to_string(v.size()) +
                                " values");
  return {v[0], v[1], v[2] * std::numbers::pi / 180};
}

TableSpec read_table(const Config& t) {
  TableSpec table;
  table.size_x = t.get_double("size_x", table.size_x, 1e-3, 100);
  table.size_y = t.get_double("size_y", table.size_y, 1e-3, 100);
  table.thickness = t.get_double("thickness", table.thickness, 1e-4, 10);
  return table;
}

// The pose of camera: {distance, elevation_deg, azimuth_deg}, looking at the table's centre.
Eigen::Isometry3d read_camera(const Config& c) {
  CameraPoseRanges fixed;
  const double d = c.require_double("distance", 1e-3, 100);
  const double el = c.require_double("elevation_deg", 1e-3, 90);
  const double az = c.get_double("azimuth_deg", -90, -360, 360);
  fixed.distance = {d, d};
  fixed.elevation_deg = {el, el};
  fixed.azimuth_deg = {az, az};
  fixed.look_at_jitter = 0;
  Rng unused(0);  // every range is a single value
  return RayCastCamera::sample_pose(fixed, unused);
}

// Object k of objects: {k: {family, params, color, initial, target}}, into s.
void read_object(const Config& o, int k, SceneSpec& s) {
  static const Eigen::Vector3f palette[] = {{0.85f, 0.15f, 0.1f}, {0.1f, 0.3f, 0.85f},
                                            {0.15f, 0.75f, 0.2f}, {0.9f, 0.8f, 0.1f},
                                            {0.6f, 0.2f, 0.7f},   {0.1f, 0.7f, 0.7f}};
  const ShapeFamily f = family_from_name(o.require_string("family"));
  const std::vector<double> c = o.get_double_list(
      "color", {palette[k % 6].x(), palette[k % 6].y(), palette[k % 6].z()}, 0.0, 1.0);
  NERP_CHECK(c.size() == 3, where(o.file(), o.path() + ".color") + ": expected [r, g, b]");
  try {
    s.shapes.push_back(
        make_shape(f, o.require_double_list("params"), Eigen::Vector3f(c[0], c[1], c[2])));
  } catch (const Error& e) {
    throw Error(where(o.file(), o.path() + ".params") + ": " + e.what());
  }
  s.initial.push_back(pose_from(o, "initial"));
  s.target.push_back(pose_from(o, "target"));
}

// Every object on the table and clear of the others, at its initial and at its target pose.
void check_placements(const SceneSpec& s, const std::string& path) {
  for (const bool at_target : {false, true}) {
    const World w = build_world(s, at_target ? s.target : s.initial);
    for (int k = 0; k < s.size(); ++k) {
      const std::string what =
          path + ": objects." + std::to_string(k) + (at_target ? ".target" : ".initial");
      NERP_CHECK(w.on_table(k + 1), what + ": the object does not stand on the table");
      const auto hit = w.colliding_with(k + 1);
      NERP_CHECK(hit.empty(),
                 what + ": overlaps object " + std::to_string(hit.empty() ? 0 : hit[0] - 1));
    }
  }
}

}  // namespace

SceneSpec load_scene_file(const std::string& path, std::optional<Eigen::Isometry3d>* camera) {
  const Config cfg = Config::load(path);
  SceneSpec s;
  s.table = read_table(cfg.section("table"));
  if (camera) *camera = std::nullopt;
  if (cfg.has("camera")) {
    const Eigen::Isometry3d pose = read_camera(cfg.section("camera"));
    if (camera) *camera = pose;
  }
  const Config objects = cfg.section("objects");
  for (int k = 0; objects.has(std::to_string(k)); ++k)
    read_object(objects.section(std::to_string(k)), k, s);
  cfg.check_unknown_keys();
  NERP_CHECK(s.size() >= 1, path + ": objects: expected objects numbered 0, 1, ...");
  s.table.validate();
  check_placements(s, path);
  return s;
}

}  // namespace nerp::sim
