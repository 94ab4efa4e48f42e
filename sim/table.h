#pragma once
// The tabletop and planar poses on it. The table frame has its origin at the centre of the top
// surface, z up (docs/design.md §4); objects stand on z = 0.
#include <Eigen/Geometry>

namespace nerp::sim {

struct TableSpec {
  double size_x = 0.8;      // metres along x
  double size_y = 0.6;      // metres along y
  double thickness = 0.04;  // the top spans z in [-thickness, 0]

  // Throws nerp::Error naming the field and value when a size is not positive.
  void validate() const;
  double half_x() const { return size_x / 2; }
  double half_y() const { return size_y / 2; }
};

// An upright object's pose on the table: position of its base centre and rotation about z.
struct PlanarPose {
  double x = 0, y = 0, yaw = 0;

  Eigen::Isometry3d isometry() const;
  // Drops z, roll and pitch (callers use it for upright poses).
  static PlanarPose from_isometry(const Eigen::Isometry3d& pose);
  bool operator==(const PlanarPose&) const = default;
};

// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

}  // namespace nerp::sim
