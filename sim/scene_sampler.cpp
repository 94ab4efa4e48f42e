#include "sim/scene_sampler.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace nerp::sim {
namespace {

// No sampled object has a footprint smaller than this at scale 1 (smallest box: 4 x 4 cm;
// smallest irregular polygon: ~15 cm^2). Used only to reject impossible requests up front.
constexpr double kMinFootprintArea = 0.0015;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_range(const Range& r, const char* name) {
  NERP_CHECK(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo > 0 && r.lo <= r.hi,
             std::string("scene.") + name + ": expected 0 < lo <= hi metres, got [" + num(r.lo) +
                 ", " + num(r.hi) + "]");
}

}  // namespace

Range read_range(const Config& c, const std::string& key, Range def, double lo_min, double hi_max) {
  const std::vector<double> v = c.get_double_list(key, {def.lo, def.hi}, lo_min, hi_max);
  const std::string name = where(c.file(), c.path().empty() ? key : c.path() + "." + key);
  NERP_CHECK(v.size() == 2,
             name + ": expected [lo, hi], got " + std::to_string(v.size()) + " values");
  NERP_CHECK(v[0] <= v[1], name + ": expected lo <= hi, got [" + std::to_string(v[0]) + ", " +
                               std::to_string(v[1]) + "]");
  return {v[0], v[1]};
}

void SceneSamplerParams::validate() const {
  NERP_CHECK(
      num_objects >= 2 && num_objects <= 8,
      "scene.num_objects: expected an integer in [2, 8], got " + std::to_string(num_objects));
  check_range(table_size_x, "table_size_x");
  check_range(table_size_y, "table_size_y");
  NERP_CHECK(table_thickness > 0,
             "scene.table_thickness: expected > 0 metres, got " + num(table_thickness));
  NERP_CHECK(!families.empty(), "scene.families: expected at least one shape family, got none");
  NERP_CHECK(shapes.scale > 0, "scene.shapes.scale: expected > 0, got " + num(shapes.scale));
  NERP_CHECK(min_gap >= 0, "scene.min_gap: expected >= 0 metres, got " + num(min_gap));
  NERP_CHECK(edge_margin >= 0, "scene.edge_margin: expected >= 0 metres, got " + num(edge_margin));
  NERP_CHECK(placement_attempts > 0 && layout_attempts > 0 && target_attempts > 0,
             "scene.*_attempts: expected positive attempt limits, got placement " +
                 std::to_string(placement_attempts) + ", layout " +
                 std::to_string(layout_attempts) + ", target " + std::to_string(target_attempts));
  if (target_layout == TargetLayout::kSort)
    NERP_CHECK(families.size() >= 2 && static_cast<std::size_t>(num_objects) >= families.size(),
               "scene.target_layout: sort needs at least two families and one object of each, "
               "got " +
                   std::to_string(families.size()) + " families for " +
                   std::to_string(num_objects) + " objects");
  // Even the smallest objects, spaced by min_gap, must fit on the largest table.
  const double side = std::sqrt(kMinFootprintArea) * shapes.scale + min_gap;
  const double need = num_objects * side * side;
  const double usable = std::max(0.0, table_size_x.hi - 2 * edge_margin) *
                        std::max(0.0, table_size_y.hi - 2 * edge_margin);
  NERP_CHECK(need <= usable,
             "scene.num_objects: " + std::to_string(num_objects) +
                 " objects cannot fit: they need at least " + num(need) +
                 " m^2 but the largest table (table_size_x.hi = " + num(table_size_x.hi) +
                 ", table_size_y.hi = " + num(table_size_y.hi) + ") has " + num(usable) +
                 " m^2 usable");
}

std::vector<int> random_derangement(int n, Rng& rng) {
  NERP_CHECK(n >= 2, "random_derangement: n: expected >= 2, got " + std::to_string(n));
  std::vector<int> p(static_cast<std::size_t>(n));
  // Rejection of uniform permutations: about e tries on average, exactly uniform.
  for (;;) {
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = i;
    rng.shuffle(p);
    bool fixed = false;
    for (int i = 0; i < n; ++i) fixed = fixed || p[static_cast<std::size_t>(i)] == i;
    if (!fixed) return p;
  }
}

SceneSampler::SceneSampler(const SceneSamplerParams& params) : params_(params) {
  params_.validate();
}

bool SceneSampler::sort_targets(SceneSpec& scene, World& w, Rng& rng) const {
  const SceneSamplerParams& p = params_;
  const int n = p.num_objects;
  const auto strips = static_cast<double>(p.families.size());
  const double hx = scene.table.half_x() - p.edge_margin, hy = scene.table.half_y() - p.edge_margin;
  const double width = 2 * hx / strips;
  scene.target.clear();
  for (int k = 0; k < n; ++k) {
    const Shape& s = scene.shapes[static_cast<std::size_t>(k)];
    const PlanarPose& from = scene.initial[static_cast<std::size_t>(k)];
    const double x0 = -hx + width * static_cast<double>(k % p.families.size()) + s.radius;
    const double x1 = x0 + width - 2 * s.radius, ry = std::max(0.0, hy - s.radius);
    if (x1 < x0) return false;  // the strip is narrower than the object
    bool placed = false;
    for (int a = 0; a < p.placement_attempts && !placed; ++a) {
      const double yaw = p.random_target_yaw ? rng.uniform(-M_PI, M_PI) : from.yaw;
      const PlanarPose pose{rng.uniform(x0, x1), rng.uniform(-ry, ry), yaw};
      if (std::hypot(pose.x - from.x, pose.y - from.y) < kSortMinMove) continue;
      w.set_pose(k + 1, pose);
      bool clear = w.on_table(k + 1, p.edge_margin);
      for (int j = 1; j <= k && clear; ++j) clear = !w.collides(k + 1, j, p.min_gap);
      if (clear) {
        scene.target.push_back(pose);
        placed = true;
      }
    }
    if (!placed) return false;
  }
  return true;
}

std::optional<SceneSpec> SceneSampler::sample(Rng& rng) {
  const SceneSamplerParams& p = params_;
  ++stats_.problems;
  SceneSpec scene;
  scene.table.size_x = rng.uniform(p.table_size_x.lo, p.table_size_x.hi);
  scene.table.size_y = rng.uniform(p.table_size_y.lo, p.table_size_y.hi);
  scene.table.thickness = p.table_thickness;
  const bool sort = p.target_layout == TargetLayout::kSort;
  for (int k = 0; k < p.num_objects; ++k)
    scene.shapes.push_back(sort ? sample_shape(p.families[k % p.families.size()], rng, p.shapes)
                                : sample_shape(p.families, rng, p.shapes));
  const int n = p.num_objects;
  const double hx = scene.table.half_x() - p.edge_margin, hy = scene.table.half_y() - p.edge_margin;

  for (int layout = 0; layout < p.layout_attempts; ++layout) {
    if (layout > 0) ++stats_.layout_retries;
    World w(scene.table);
    scene.initial.clear();
    bool placed_all = true;
    for (int k = 0; k < n && placed_all; ++k) {
      const Shape& s = scene.shapes[static_cast<std::size_t>(k)];
      const double rx = std::max(0.0, hx - s.radius), ry = std::max(0.0, hy - s.radius);
      const int id = w.add(s, PlanarPose{});
      placed_all = false;
      for (int a = 0; a < p.placement_attempts; ++a) {
        const PlanarPose pose{rng.uniform(-rx, rx), rng.uniform(-ry, ry), rng.uniform(-M_PI, M_PI)};
        w.set_pose(id, pose);
        if (w.on_table(id, p.edge_margin) && w.colliding_with(id, p.min_gap).empty()) {
          scene.initial.push_back(pose);
          placed_all = true;
          break;
        }
      }
    }
    if (!placed_all) continue;

    if (sort) {
      for (int t = 0; t < p.target_attempts; ++t) {
        if (sort_targets(scene, w, rng)) return scene;
        ++stats_.target_retries;
      }
      continue;
    }
    for (int t = 0; t < p.target_attempts; ++t) {
      const std::vector<int> sigma = random_derangement(n, rng);
      scene.target.clear();
      for (int k = 0; k < n; ++k) {
        const PlanarPose& src =
            scene.initial[static_cast<std::size_t>(sigma[static_cast<std::size_t>(k)])];
        const double yaw = p.random_target_yaw ? rng.uniform(-M_PI, M_PI)
                                               : scene.initial[static_cast<std::size_t>(k)].yaw;
        scene.target.push_back({src.x, src.y, yaw});
        w.set_pose(k + 1, scene.target.back());
      }
      bool ok = true;
      for (int a = 1; a <= n && ok; ++a) {
        ok = w.on_table(a, p.edge_margin);
        for (int b = a + 1; b <= n && ok; ++b) ok = !w.collides(a, b, p.min_gap);
      }
      if (ok) return scene;
      ++stats_.target_retries;
    }
  }
  ++stats_.failures;
  return std::nullopt;
}

}  // namespace nerp::sim
