#pragma once
// A planar free region: the points of an axis-aligned box that lie outside a set of discs.
// It is where an object's centre may go when it is put down clear of the table edge and of
// other objects' footprints (a storage spot, docs/design.md §6.7).
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace nerp {

struct Disc {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;  // >= 0
};

struct FreeRegion {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  // the box
  std::vector<Disc> keep_out;  // open discs: a point on a circle is free

  // True when p lies in the box (within tol) and no closer than radius - tol to any centre.
  bool contains(const Eigen::Vector2d& p, double tol = 1e-9) const;

  // The point of the region nearest to q (Euclidean).
  //   requires: lo <= hi componentwise, radii >= 0, all finite (throws nerp::Error otherwise).
  //   ensures:  nullopt iff the region is empty; otherwise r = *nearest(q) satisfies
  //             contains(r, 1e-9) and |r - q| <= |p - q| for every p in the region (exact: the
  //             nearest point is q itself, a projection onto one circle or box side, or a
  //             vertex where two of those boundaries meet; all of them are tried).
  std::optional<Eigen::Vector2d> nearest(const Eigen::Vector2d& q) const;
};

}  // namespace nerp
