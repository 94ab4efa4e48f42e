#include "graph/table_estimate.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/field_check.h"
#include "graph/pcl_clustering.h"

namespace nerp::graph {
namespace {

// An orthonormal basis (u, v) of the plane with normal n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d seed =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = (seed - n * n.dot(seed)).normalized();
  return {u, n.cross(u)};
}

// Where a table's points along one axis begin and end: 1 mm bins, the first and the last
// holding at least a quarter of the median non-empty bin (perspective changes the density a few
// times across a table, objects occlude parts of it; noise outliers are sparse).
std::pair<double, double> edges_along(const std::vector<double>& s) {
  constexpr double kBin = 0.001;
  const auto [lo_it, hi_it] = std::minmax_element(s.begin(), s.end());
  const double lo = *lo_it;
  const auto bins = static_cast<std::size_t>((*hi_it - lo) / kBin) + 1;
  std::vector<int> count(bins, 0);
  for (double x : s) ++count[std::min(bins - 1, static_cast<std::size_t>((x - lo) / kBin))];
  std::vector<int> filled;
  for (int c : count)
    if (c > 0) filled.push_back(c);
  std::nth_element(filled.begin(), filled.begin() + static_cast<std::ptrdiff_t>(filled.size() / 2),
                   filled.end());
  const double cut = 0.25 * filled[filled.size() / 2];
  std::size_t first = 0, last = bins - 1;
  while (first < last && count[first] < cut) ++first;
  while (last > first && count[last] < cut) --last;
  return {lo + static_cast<double>(first) * kBin, lo + static_cast<double>(last + 1) * kBin};
}

}  // namespace

void TableEstimateParams::validate() const {
  const std::string prefix = "table.";
  require_in_range(prefix, "plane_distance", plane_distance, 1e-5, 0.5);
  require_in_range(prefix, "plane_iterations", plane_iterations, 1, 1e6);
  require_in_range(prefix, "max_tilt_deg", max_tilt_deg, 0.01, 89);
  require_in_range(prefix, "min_inliers", min_inliers, 3, 1e9);
  require_in_range(prefix, "cover_margin", cover_margin, 0, 0.5);
  require_in_range(prefix, "rest_height", rest_height, 0, 1);
}

TableEstimateParams TableEstimateParams::from_config(const Config& s) {
  TableEstimateParams p;
  p.plane_distance = s.get_double("plane_distance", p.plane_distance, 1e-5, 0.5);
  p.plane_iterations = s.get_int("plane_iterations", p.plane_iterations, 1, 1000000);
  p.max_tilt_deg = s.get_double("max_tilt_deg", p.max_tilt_deg, 0.01, 89);
  p.min_inliers = s.get_int("min_inliers", p.min_inliers, 3, 1000000000);
  p.cover_objects = s.get_bool("cover_objects", p.cover_objects);
  p.cover_margin = s.get_double("cover_margin", p.cover_margin, 0, 0.5);
  p.rest_height = s.get_double("rest_height", p.rest_height, 0, 1);
  return p;
}

TableEstimate estimate_table(const MatT<float>& points, const std::optional<Eigen::Vector3d>& up,
                             const TableEstimateParams& params,
                             const std::optional<Eigen::Vector3d>& forward) {
  params.validate();
  NERP_CHECK_SHAPE(points.cols() == 3,
                   "estimate_table: points must be (N, 3), got " + shape_str(points));
  std::vector<float> xyz;  // the finite rows, (n, 3) row-major
  xyz.reserve(static_cast<std::size_t>(points.size()));
  for (Index i = 0; i < points.rows(); ++i)
    if (points.row(i).allFinite())
      for (int c = 0; c < 3; ++c) xyz.push_back(points(i, c));
  const std::size_t n = xyz.size() / 3;

  // 1. The plane, its normal towards the camera (the input origin) or along up.
  detail::PlaneFitParams fit;
  fit.distance = static_cast<float>(params.plane_distance);
  fit.iterations = params.plane_iterations;
  if (up) {
    const Eigen::Vector3d a = up->normalized();
    fit.use_axis = true;
    fit.axis = {static_cast<float>(a.x()), static_cast<float>(a.y()), static_cast<float>(a.z())};
    fit.eps_angle_deg = static_cast<float>(params.max_tilt_deg);
  }
  const detail::PlaneFitResult plane = detail::pcl_fit_plane(xyz.data(), n, fit);
  NERP_CHECK(plane.found, "no table plane found: RANSAC found no plane among " + std::to_string(n) +
                              " points" +
                              (up ? " within table.max_tilt_deg of the base's up axis" : ""));
  // Unit in double: the frame built on it below is then rigid to double precision.
  Eigen::Vector3d normal = Eigen::Vector3d(plane.plane[0], plane.plane[1], plane.plane[2]);
  const double norm = normal.norm();
  normal /= norm;
  double d = plane.plane[3] / norm;
  const bool flip = up ? normal.dot(*up) < 0 : d < 0;  // the origin is on the positive side
  if (flip) normal = -normal, d = -d;

  // 2-3. Inliers projected on the plane, their minimum-area rectangle.
  const auto [u, v] = plane_basis(normal);
  std::vector<cv::Point2f> flat;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (std::abs(normal.dot(p) + d) > params.plane_distance) continue;
    flat.emplace_back(static_cast<float>(u.dot(p)), static_cast<float>(v.dot(p)));
  }
  NERP_CHECK(static_cast<int>(flat.size()) >= params.min_inliers,
             "no table plane found: its plane holds " + std::to_string(flat.size()) +
                 " points, fewer than table.min_inliers = " + std::to_string(params.min_inliers));
  // The rectangle's orientation from OpenCV's minimum-area rectangle; its sides from where
  // the inliers' density along each axis ends (edges_along): minAreaRect alone is set by single
  // points, and depth noise at the table's grazing edges throws a few centimetres out.
  const cv::RotatedRect rect = cv::minAreaRect(flat);
  const double angle = rect.angle * M_PI / 180.0;  // of the rectangle's width side, in (u, v)
  const Eigen::Vector2d ax(std::cos(angle), std::sin(angle)), ay(-ax.y(), ax.x());
  std::vector<double> along_x, along_y;
  along_x.reserve(flat.size());
  along_y.reserve(flat.size());
  for (const cv::Point2f& q : flat) {
    along_x.push_back(ax.x() * q.x + ax.y() * q.y);
    along_y.push_back(ay.x() * q.x + ay.y() * q.y);
  }
  const auto [x0, x1] = edges_along(along_x);
  const auto [y0, y1] = edges_along(along_y);
  // The table's x: the side nearest to the base's x, its way; without a base, the longer side.
  Eigen::Vector2d side = ax;
  double size_x = x1 - x0, size_y = y1 - y0;
  const Eigen::Vector2d f =
      forward ? Eigen::Vector2d(u.dot(*forward), v.dot(*forward)) : Eigen::Vector2d::Zero();
  // A base x within ~6 degrees of the normal says nothing about the sides.
  const bool aligned = forward && f.norm() > 0.1 * forward->norm();
  if (aligned ? std::abs(f.dot(ay)) > std::abs(f.dot(ax)) : size_y > size_x)
    std::swap(size_x, size_y), side = ay;
  if (aligned && f.dot(side) < 0) side = -side;
  const Eigen::Vector2d centre = 0.5 * (x0 + x1) * ax + 0.5 * (y0 + y1) * ay;  // in (u, v)

  // 4. The table frame.
  TableEstimate t;
  t.size_x = size_x;
  t.size_y = size_y;
  t.inliers = static_cast<int>(flat.size());
  const Eigen::Vector3d x = (side.x() * u + side.y() * v).normalized();
  const Eigen::Vector3d origin = centre.x() * u + centre.y() * v - d * normal;
  t.frame_from_table.linear().col(0) = x;
  t.frame_from_table.linear().col(1) = normal.cross(x);
  t.frame_from_table.linear().col(2) = normal;
  t.frame_from_table.translation() = origin;
  return t;
}

TableEstimate cover_resting(const TableEstimate& table, const std::vector<Segment>& segments,
                            const TableEstimateParams& params) {
  params.validate();
  double x0 = -0.5 * table.size_x, x1 = 0.5 * table.size_x;
  double y0 = -0.5 * table.size_y, y1 = 0.5 * table.size_y;
  bool grown = false;
  for (const Segment& s : segments) {
    if (s.size() == 0 || s.points.col(2).minCoeff() > params.rest_height) continue;
    const double m = params.cover_margin;
    const double sx0 = s.points.col(0).minCoeff() - m, sx1 = s.points.col(0).maxCoeff() + m;
    const double sy0 = s.points.col(1).minCoeff() - m, sy1 = s.points.col(1).maxCoeff() + m;
    grown = grown || sx0 < x0 || sx1 > x1 || sy0 < y0 || sy1 > y1;
    x0 = std::min(x0, sx0), x1 = std::max(x1, sx1);
    y0 = std::min(y0, sy0), y1 = std::max(y1, sy1);
  }
  if (!grown) return table;
  TableEstimate t = table;
  t.frame_from_table =
      table.frame_from_table * Eigen::Translation3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0);
  t.size_x = x1 - x0;
  t.size_y = y1 - y0;
  return t;
}

}  // namespace nerp::graph
