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

  // How far p is inside the region: the smallest of its distances to the box's sides and to
  // the keep-out circles (negative outside). 1-Lipschitz in p.
  double clearance(const Eigen::Vector2d& p) const;

  // The point of the region farthest inside it (the centre of the largest circle that fits):
  // the best of a grid of spacing `step` over the box, refined by a grid of step / 8 around it.
  //   requires: as nearest; step > 0 and the box at most 1e4 steps a side.
  //   ensures:  nullopt iff no point of either grid lies in the region; otherwise w = *widest(step)
  //             satisfies contains(w) and clearance(w) >= max over the region of clearance
  //             - step / sqrt(2) (clearance is 1-Lipschitz and every point of the box is within
  //             step / sqrt(2) of the coarse grid). Ties go to the first point in row order, so
  //             the result is a deterministic function of the region.
  std::optional<Eigen::Vector2d> widest(double step) const;
};

}  // namespace nerp
