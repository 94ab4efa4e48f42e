#pragma once
// A snapshot of a World prepared for exact ray casting: every convex part with its table->part
// transform and world bounds, objects culled by their bounds first. Read-only after
// construction, so one RayScene may be cast from several threads. It points into the World's
// shapes: the World must outlive it and keep its objects while it is used.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

#include "sim/convex_part.h"
#include "sim/world.h"

namespace nerp::sim {

struct SceneHit {
  double t = 0;                                      // ray parameter of the hit
  int id = -1;                                       // World id; 0 = the table
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, table frame
};

class RayScene {
 public:
  explicit RayScene(const World& world);
  RayScene(const RayScene&) = delete;  // parts point at table_part_
  RayScene& operator=(const RayScene&) = delete;

  // Nearest hit of origin + t * dir with t in (0, t_max); false when none. dir need not be unit.
  bool cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max,
            SceneHit& hit) const;

 private:
  struct Part {
    const ConvexPart* part;
    Eigen::Matrix3d to_part_rot;    // table -> part rotation
    Eigen::Vector3d to_part_trans;  // table -> part translation
    Eigen::Vector3d lo, hi;         // world bounds
  };
  struct Item {
    int id;
    Eigen::Vector3d lo, hi;
    std::vector<Part> parts;
  };
  ConvexPart table_part_;
  std::vector<Item> items_;  // the table first
};

}  // namespace nerp::sim
