#include "sim/ray_scene.h"

#include <limits>

#include "sim/ray_intersect.h"

namespace nerp::sim {
namespace {

// World bounds of a part's local box under pose.
void world_bounds(const ConvexPart& p, const Eigen::Isometry3d& pose, Eigen::Vector3d& lo,
                  Eigen::Vector3d& hi) {
  const auto [l, h] = p.local_bounds();
  const Eigen::Vector3d c = pose * ((l + h) / 2), e = pose.linear().cwiseAbs() * ((h - l) / 2);
  lo = c - e;
  hi = c + e;
}

}  // namespace

RayScene::RayScene(const World& world) {
  const TableSpec& t = world.table();
  table_part_ = make_box_part({t.half_x(), t.half_y(), t.thickness / 2}, {0, 0, -t.thickness / 2});
  auto add = [&](int id, const ConvexPart& part, const Eigen::Isometry3d& object_pose) {
    if (items_.empty() || items_.back().id != id) {
      items_.push_back({id,
                        Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                        Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity()),
                        {}});
    }
    Item& item = items_.back();
    const Eigen::Isometry3d pose = object_pose * part.pose;
    const Eigen::Isometry3d inv = pose.inverse();
    Part p{&part, inv.linear(), inv.translation(), {}, {}};
    world_bounds(part, pose, p.lo, p.hi);
    item.lo = item.lo.cwiseMin(p.lo);
    item.hi = item.hi.cwiseMax(p.hi);
    item.parts.push_back(p);
  };
  add(0, table_part_, Eigen::Isometry3d::Identity());
  for (int id : world.ids())
    for (const ConvexPart& part : world.shape(id).parts) add(id, part, world.pose(id));
}

bool RayScene::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                    SceneHit& hit) const {
  const Eigen::Vector3d inv_dir = d.cwiseInverse();
  double best = t_max;
  bool found = false;
  RayHit h;
  for (const Item& item : items_) {
    double t0 = 0, t1 = best;
    if (!intersect_aabb(item.lo, item.hi, o, inv_dir, t0, t1)) continue;
    for (const Part& p : item.parts) {
      double s0 = 0, s1 = best;
      if (item.parts.size() > 1 && !intersect_aabb(p.lo, p.hi, o, inv_dir, s0, s1)) continue;
      const Eigen::Vector3d lo = p.to_part_rot * o + p.to_part_trans, ld = p.to_part_rot * d;
      if (!intersect_part(*p.part, lo, ld, 0, best, h)) continue;
      best = h.t;
      found = true;
      hit.t = h.t;
      hit.id = item.id;
      hit.normal = p.to_part_rot.transpose() * h.normal;
    }
  }
  return found;
}

}  // namespace nerp::sim
