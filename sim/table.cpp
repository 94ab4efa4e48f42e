#include "sim/table.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace nerp::sim {

void TableSpec::validate() const {
  auto check = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) {
      std::ostringstream s;
      s << "table." << name << ": expected a positive length in metres, got " << v;
      throw Error(s.str());
    }
  };
  check(size_x, "size_x");
  check(size_y, "size_y");
  check(thickness, "thickness");
}

Eigen::Isometry3d PlanarPose::isometry() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translate(Eigen::Vector3d(x, y, 0));
  p.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return p;
}

PlanarPose PlanarPose::from_isometry(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d ex = pose.linear().col(0);
  return {pose.translation().x(), pose.translation().y(), std::atan2(ex.y(), ex.x())};
}

double wrap_angle(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

}  // namespace nerp::sim
