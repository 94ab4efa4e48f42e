#include "graph/observed_cloud.h"

#include <cmath>

#include "core/error.h"

namespace nerp::graph {

void validate(const ObservedCloud& cloud, const std::string& what, bool require_ids) {
  const Index n = cloud.points.rows();
  NERP_CHECK(n > 0,
             what + ".points: expected a non-empty (N, 3) cloud, got " + shape_str(cloud.points));
  NERP_CHECK_SHAPE(cloud.points.cols() == 3,
                   what + ".points: expected (N, 3), got " + shape_str(cloud.points));
  NERP_CHECK_SHAPE(
      cloud.rgb.rows() == n && cloud.rgb.cols() == 3,
      what + ".rgb: expected " + shape_str(n, 3) + " like points, got " + shape_str(cloud.rgb));
  NERP_CHECK(require_ids ? cloud.ids.size() == static_cast<std::size_t>(n)
                         : cloud.ids.empty() || cloud.ids.size() == static_cast<std::size_t>(n),
             what + ".ids: expected " + std::to_string(n) + " instance ids" +
                 (require_ids ? "" : " or none") + ", got " + std::to_string(cloud.ids.size()));
  for (Index i = 0; i < n; ++i) {
    NERP_CHECK(cloud.points.row(i).allFinite(),
               what + ".points: row " + std::to_string(i) + " is not finite (NaN or inf)");
    const auto c = cloud.rgb.row(i);
    NERP_CHECK(c.allFinite() && c.minCoeff() >= 0 && c.maxCoeff() <= 1,
               what + ".rgb: row " + std::to_string(i) + ": expected values in [0, 1]");
  }
}

Mat transformed_points(const Mat& points, const Eigen::Isometry3d& to_from) {
  NERP_CHECK_SHAPE(points.cols() == 3 || points.rows() == 0,
                   "transformed_points: expected (N, 3), got " + shape_str(points));
  Mat out(points.rows(), 3);
  const Eigen::Matrix3d r = to_from.linear();
  const Eigen::Vector3d t = to_from.translation();
  for (Index i = 0; i < points.rows(); ++i)
    out.row(i) = (r * points.row(i).transpose().cast<double>() + t).cast<float>().transpose();
  return out;
}

ObservedCloud transformed(const ObservedCloud& cloud, const Eigen::Isometry3d& to_from) {
  ObservedCloud out = cloud;
  out.points = transformed_points(cloud.points, to_from);
  return out;
}

}  // namespace nerp::graph
