#include "plan/grasp.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "core/error.h"

namespace nerp::plan {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Wraps to (-pi/2, pi/2]: a closing axis and its reverse are the same grasp.
double wrap_half(double yaw) {
  double a = std::remainder(yaw, kPi);  // [-pi/2, pi/2]
  if (a <= -kPi / 2) a += kPi;
  return a;
}

std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

void check_cloud(const Mat& cloud, const std::string& name, bool allow_empty) {
  NERP_CHECK_SHAPE(cloud.cols() == 3 || (allow_empty && cloud.rows() == 0),
                   "plan_grasps: " + name + " " + shape_str(cloud) + ", expected (N, 3)");
  NERP_CHECK(allow_empty || cloud.rows() >= 1,
             "plan_grasps: " + name + " is empty, expected at least one observed point");
  for (Index i = 0; i < cloud.rows(); ++i)
    NERP_CHECK(cloud.row(i).allFinite(), "plan_grasps: " + name + " point " + std::to_string(i) +
                                             " is not finite, expected x, y, z in metres");
}

// Extent [lo, hi] of the cloud's xy projected on the unit direction u.
// cloud (N, 3), N >= 1.
std::pair<double, double> extent(const Mat& cloud, const Eigen::Vector2d& u) {
  double lo = kInf, hi = -kInf;
  for (Index i = 0; i < cloud.rows(); ++i) {
    const double t = u.x() * cloud(i, 0) + u.y() * cloud(i, 1);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return {lo, hi};
}

Eigen::Vector2d dir(double yaw) {
  return {std::cos(yaw), std::sin(yaw)};
}

// The minor principal axis of the footprint: PCA of xy gives the direction, then a fine search
// within +-15 degrees picks the direction of least extent, which a one-sided view (extra points
// on the visible side faces) shifts far less than it shifts the covariance.
// cloud (N, 3), N >= 1. Returns yaw in (-pi/2, pi/2].
double minor_axis(const Mat& cloud) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (Index i = 0; i < cloud.rows(); ++i) mean += Eigen::Vector2d(cloud(i, 0), cloud(i, 1));
  mean /= static_cast<double>(cloud.rows());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (Index i = 0; i < cloud.rows(); ++i) {
    const Eigen::Vector2d d = Eigen::Vector2d(cloud(i, 0), cloud(i, 1)) - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d minor = eig.eigenvectors().col(0);  // eigenvalues ascending
  const double yaw0 = std::atan2(minor.y(), minor.x());
  double best_yaw = yaw0, best_width = kInf;
  constexpr int kSteps = 60;  // 0.25 degree resolution
  const double range = 15.0 * kPi / 180.0;
  for (int k = -kSteps; k <= kSteps; ++k) {
    const double yaw = yaw0 + range * k / kSteps;
    const auto [lo, hi] = extent(cloud, dir(yaw));
    // Strictly smaller: ties (a round footprint) keep the PCA direction.
    if (hi - lo < best_width - 1e-12) {
      best_width = hi - lo;
      best_yaw = yaw;
    }
  }
  return wrap_half(best_yaw);
}

// Minor axis, major axis, then the other evenly spaced yaws nearest the minor axis first.
std::vector<double> candidate_yaws(double minor, int num_yaws) {
  std::vector<double> out{minor, wrap_half(minor + kPi / 2)};
  std::vector<double> between;
  for (int k = 1; k < num_yaws; ++k) {
    const double offset = kPi * k / num_yaws;
    if (std::abs(offset - kPi / 2) < 1e-9) continue;  // the major axis, already in
    between.push_back(offset);
  }
  std::stable_sort(between.begin(), between.end(),
                   [](double a, double b) { return std::min(a, kPi - a) < std::min(b, kPi - b); });
  for (const double o : between) out.push_back(wrap_half(minor + o));
  return out;
}

// A finger's vertical sweep in the closing-axis frame: a in [a0, a1] along the axis, b in
// [b0, b1] across, z from z0 up (the hand comes down from above).
struct Sweep {
  double a0, a1, b0, b1, z0;
  double distance(double a, double b, double z) const {
    const double da = std::max({a0 - a, 0.0, a - a1});
    const double db = std::max({b0 - b, 0.0, b - b1});
    const double dz = std::max(z0 - z, 0.0);
    return std::sqrt(da * da + db * db + dz * dz);
  }
  bool strictly_inside(double a, double b, double z) const {
    return a > a0 && a < a1 && b > b0 && b < b1 && z > z0;
  }
};

}  // namespace

Vec3d GraspCandidate::axis() const {
  return {std::cos(yaw), std::sin(yaw), 0};
}

Eigen::Isometry3d GraspCandidate::tcp_pose() const {
  const Vec3d y = axis();
  const Vec3d z(0, 0, -1);
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = tcp;
  return pose;
}

std::string GraspResult::summary(int max_reasons) const {
  std::ostringstream s;
  if (!candidates.empty()) {
    s << candidates.size() << " feasible grasp(s), best yaw "
      << fmt("%.1f deg, opening %.3f m", candidates[0].yaw * 180 / kPi, candidates[0].opening);
    return s.str();
  }
  s << "no grasp";
  if (rejected.empty()) return s.str();
  s << ":";
  const int n = std::min(max_reasons, static_cast<int>(rejected.size()));
  for (int i = 0; i < n; ++i) {
    const GraspRejection& r = rejected[static_cast<std::size_t>(i)];
    s << (i ? "; " : " ") << fmt("yaw %.1f deg", r.yaw * 180 / kPi);
    if (r.offset != 0) s << fmt(" shifted %+.3f m", r.offset);
    s << ": " << r.reason;
  }
  if (static_cast<int>(rejected.size()) > n) s << "; (" << rejected.size() - n << " more)";
  // A hollow object's rim rejections come after the ordinary ones: name the first, which says
  // why even the rim would not do.
  for (std::size_t i = static_cast<std::size_t>(n); i < rejected.size(); ++i)
    if (rejected[i].reason.rfind("rim:", 0) == 0) {
      s << "; first " << fmt("yaw %.1f deg ", rejected[i].yaw * 180 / kPi) << rejected[i].reason;
      break;
    }
  return s.str();
}

std::array<Vec3d, 8> GripperBox::corners() const {
  std::array<Vec3d, 8> out;
  for (int k = 0; k < 8; ++k) {
    const Vec3d sign((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
    out[static_cast<std::size_t>(k)] = centre + rotation * sign.cwiseProduct(half_extents);
  }
  return out;
}

bool GripperBox::contains(const Vec3d& p, double grow) const {
  const Vec3d local = rotation.transpose() * (p - centre);
  return (local.array().abs() <= half_extents.array() + grow).all();
}

std::array<GripperBox, 2> finger_boxes(const GraspCandidate& grasp, const GraspParams& params) {
  Eigen::Matrix3d r;
  r.col(0) = grasp.axis();
  r.col(1) = Vec3d(-std::sin(grasp.yaw), std::cos(grasp.yaw), 0);
  r.col(2) = Vec3d::UnitZ();
  const Vec3d half(params.finger_width / 2, params.finger_depth / 2, params.finger_length / 2);
  const double along = grasp.opening / 2 + params.finger_width / 2;
  std::array<GripperBox, 2> out;
  for (int side = 0; side < 2; ++side) {
    GripperBox& f = out[static_cast<std::size_t>(side)];
    f.rotation = r;
    f.half_extents = half;
    f.centre =
        grasp.tcp + (side ? along : -along) * r.col(0) + Vec3d(0, 0, params.finger_length / 2);
  }
  return out;
}

GripperBox palm_box(const GraspCandidate& grasp, const GraspParams& params, double palm_height) {
  GripperBox box;
  box.rotation.col(0) = grasp.axis();
  box.rotation.col(1) = Vec3d(-std::sin(grasp.yaw), std::cos(grasp.yaw), 0);
  box.rotation.col(2) = Vec3d::UnitZ();
  box.half_extents = Vec3d(params.palm_width / 2, params.palm_depth / 2, palm_height / 2);
  box.centre = grasp.tcp + Vec3d(0, 0, params.finger_length + palm_height / 2);
  return box;
}

namespace {

// The object's cloud seen along one closing axis u (yaw) and its in-plane normal v.
struct AxisView {
  double yaw = 0;
  Eigen::Vector2d u, v;
  std::vector<double> a, b;  // (N) each point's coordinate along u and along v
  double b_lo = kInf, b_hi = -kInf;

  AxisView(const Mat& object, double yaw_) : yaw(yaw_), u(dir(yaw_)), v(dir(yaw_ + kPi / 2)) {
    a.resize(static_cast<std::size_t>(object.rows()));
    b.resize(a.size());
    for (Index i = 0; i < object.rows(); ++i) {
      const std::size_t s = static_cast<std::size_t>(i);
      a[s] = u.x() * object(i, 0) + u.y() * object(i, 1);
      b[s] = v.x() * object(i, 0) + v.y() * object(i, 1);
      b_lo = std::min(b_lo, b[s]);
      b_hi = std::max(b_hi, b[s]);
    }
  }
};

std::string check_hand(const AxisView& view, double a_lo, double a_hi, double b_c, double top,
                       double tcp_z, double gap, const Mat& object, const std::vector<Mat>& others,
                       const GraspParams& params, const Eigen::Vector2d& footprint_centre,
                       GraspCandidate* out);

// The gap each open finger leaves beside an object `width` wide along the closing axis: margin,
// or for an object too wide for the stroke with it, what the stroke leaves, but not below
// min_margin (the caller then rejects the opening). The view's errors are a few millimetres, so
// a 7.3 cm object need not be left for lack of a 5 mm gap; the descent's own contact test still
// guards the fingers (plan/panda_motion.h).
double gap_for(double width, const GraspParams& params) {
  if (width + 2 * params.margin <= params.max_opening) return params.margin;
  return std::max(std::min(params.margin, params.min_margin), (params.max_opening - width) / 2);
}

// gap_for's gap into *gap; "" when the opening it needs fits the stroke, else the reason.
std::string fit_gap(double width, const GraspParams& params, double* gap) {
  *gap = gap_for(width, params);
  const double opening = width + 2 * *gap;
  if (opening <= params.max_opening + 1e-12) return "";  // gap_for's opening may round above it
  return fmt("opening %.3f m (width %.3f m + 2 x %.3f m gap) exceeds the gripper's %.3f m", opening,
             width, *gap, params.max_opening);
}

// Where fingertips hold a convex object without a wedge above them: one kWidestBin slice below
// the highest slice of the band's points whose extent along the closing axis is within
// kWidestTolerance of the widest slice's (a straight-sided object's top slice; an ellipsoid's
// slice at its equator, each slice's extent being that of its widest points).
// Returns the height (metres above the table), or `top` when no slice holds two points.
//   band: indices of the band's points in `object` (N, 3); view.a their closing-axis coordinate.
double widest_section_z(const AxisView& view, const Mat& object, const std::vector<Index>& band,
                        double top) {
  constexpr double kWidestBin = 0.005, kWidestTolerance = 0.0005;  // metres
  const int bins = std::max(1, static_cast<int>(std::ceil(top / kWidestBin)));
  std::vector<double> lo(static_cast<std::size_t>(bins), kInf), hi(lo.size(), -kInf);
  for (const Index i : band) {
    const auto b = static_cast<std::size_t>(
        std::clamp(static_cast<int>(object(i, 2) / kWidestBin), 0, bins - 1));
    lo[b] = std::min(lo[b], view.a[static_cast<std::size_t>(i)]);
    hi[b] = std::max(hi[b], view.a[static_cast<std::size_t>(i)]);
  }
  double widest = 0;
  for (std::size_t b = 0; b < lo.size(); ++b)
    if (hi[b] > lo[b]) widest = std::max(widest, hi[b] - lo[b]);
  for (int b = bins - 1; b >= 0; --b) {
    const auto k = static_cast<std::size_t>(b);
    if (hi[k] > lo[k] && hi[k] - lo[k] >= widest - kWidestTolerance) return (b - 1) * kWidestBin;
  }
  return top;
}

// The highest z of the object's points (N, 3) under the palm's footprint centred at (a_c, b_c)
// on the candidate's axes; -inf without a palm or without points under it.
double highest_under_palm(const AxisView& view, double a_c, double b_c, const Mat& object,
                          const GraspParams& params) {
  double highest = -kInf;
  if (params.palm_width <= 0 || params.palm_depth <= 0) return highest;
  for (Index i = 0; i < object.rows(); ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    if (std::abs(view.a[s] - a_c) < params.palm_width / 2 &&
        std::abs(view.b[s] - b_c) < params.palm_depth / 2)
      highest = std::max(highest, static_cast<double>(object(i, 2)));
  }
  return highest;
}

// One candidate: the axis, shifted sideways by `shift` from the middle of the object's extent
// across it. Returns "" and fills *out when feasible, else the reason it is not.
std::string evaluate(const AxisView& view, double shift, const Mat& object,
                     const std::vector<Mat>& others, const GraspParams& params,
                     const Eigen::Vector2d& footprint_centre, GraspCandidate* out) {
  const double half_depth = params.finger_depth / 2;
  const double b_c = (view.b_lo + view.b_hi) / 2 + shift;
  // The object's points under the fingers' band (grown by the margin) fix the width: the
  // fingers sweep down past all of them.
  double a_lo = kInf, a_hi = -kInf, top = -kInf;
  int band = 0;
  std::vector<Index> band_points;  // kept only for below_widest
  for (Index i = 0; i < object.rows(); ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    if (std::abs(view.b[s] - b_c) > half_depth + params.margin) continue;
    ++band;
    if (params.below_widest) band_points.push_back(i);
    a_lo = std::min(a_lo, view.a[s]);
    a_hi = std::max(a_hi, view.a[s]);
    top = std::max(top, static_cast<double>(object(i, 2)));
  }
  if (band < params.min_band_points)
    return fmt("only %.0f observed points under the fingers, expected >= %.0f", band,
               params.min_band_points);
  const double width = a_hi - a_lo;
  double gap = 0;
  if (std::string why = fit_gap(width, params, &gap); !why.empty()) return why;
  // The table top is z = 0 and objects stand on it, so the top is also the height.
  double depth = std::min(params.depth_fraction * top, params.finger_length);
  if (params.below_widest)
    depth = std::clamp(top - widest_section_z(view, object, band_points, top), depth,
                       params.finger_length);
  // The palm sits finger_length above the fingertips and must clear every point of the object
  // under it, not only the band's: a top that is level in the world is tilted by micrometres in
  // an estimated table frame (or rough under depth noise), and with the fingers at full length a
  // point a micrometre above the band's top would sit in the palm (docs/design.md §9).
  const double palm_floor =
      highest_under_palm(view, (a_lo + a_hi) / 2, b_c, object, params) - params.finger_length;
  const double tcp_z = std::max({top - depth, palm_floor, params.table_clearance});
  const double grip = top - tcp_z;
  // The tolerance absorbs float32 cloud coordinates (0.015f is 0.01499999966).
  if (grip < params.min_grip_depth - 1e-6)
    return fmt(
        "object top %.3f m leaves a %.3f m grip above the table clearance, expected "
        ">= %.3f m",
        top, grip, params.min_grip_depth);
  if (tcp_z < params.table_clearance)  // guards the max above against later edits
    return fmt("fingertips at z %.3f m, below the table clearance %.3f m", tcp_z,
               params.table_clearance);

  return check_hand(view, a_lo, a_hi, b_c, top, tcp_z, gap, object, others, params,
                    footprint_centre, out);
}

// The tests every candidate passes once its width [a_lo, a_hi] along view.u, its centre b_c
// across, the object's top, the fingertip height and each finger's gap are known: the fingers' and
// the palm's sweeps must hold none of the object's own points and keep obstacle_margin from the
// others'. Fills *out (the ordinary score) and returns "" when feasible, else the reason. object
// (N, 3), the cloud view was built from; others[j] (M_j, 3).
std::string check_hand(const AxisView& view, double a_lo, double a_hi, double b_c, double top,
                       double tcp_z, double gap, const Mat& object, const std::vector<Mat>& others,
                       const GraspParams& params, const Eigen::Vector2d& footprint_centre,
                       GraspCandidate* out) {
  const double half_depth = params.finger_depth / 2;
  const double width = a_hi - a_lo;
  const double opening = width + 2 * gap;
  const double grip = top - tcp_z;
  const double a_c = (a_lo + a_hi) / 2;
  std::vector<Sweep> sweeps{Sweep{a_c - opening / 2 - params.finger_width, a_c - opening / 2,
                                  b_c - half_depth, b_c + half_depth, tcp_z},
                            Sweep{a_c + opening / 2, a_c + opening / 2 + params.finger_width,
                                  b_c - half_depth, b_c + half_depth, tcp_z}};
  if (params.palm_width > 0 && params.palm_depth > 0)
    sweeps.push_back(Sweep{a_c - params.palm_width / 2, a_c + params.palm_width / 2,
                           b_c - params.palm_depth / 2, b_c + params.palm_depth / 2,
                           tcp_z + params.finger_length});
  // Guard: by construction no own point is under a finger (nor above the fingers, under the
  // palm); if one is, closing would squeeze the object instead of gripping it.
  int own_inside = 0;
  for (Index i = 0; i < object.rows(); ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    for (const Sweep& sw : sweeps)
      if (sw.strictly_inside(view.a[s], view.b[s], object(i, 2))) ++own_inside;
  }
  if (own_inside > 0)
    return fmt("%.0f of the object's own points inside an open finger or the palm", own_inside);

  double clearance = kInf;
  for (std::size_t j = 0; j < others.size(); ++j) {
    const Mat& o = others[j];
    for (Index i = 0; i < o.rows(); ++i) {
      const double pa = view.u.x() * o(i, 0) + view.u.y() * o(i, 1);
      const double pb = view.v.x() * o(i, 0) + view.v.y() * o(i, 1);
      for (const Sweep& sw : sweeps) clearance = std::min(clearance, sw.distance(pa, pb, o(i, 2)));
      if (clearance <= params.obstacle_margin)
        return fmt("the hand's sweep passes %.3f m from other cloud %.0f, expected > %.3f m",
                   clearance, static_cast<double>(j), params.obstacle_margin);
    }
  }

  const Eigen::Vector2d xy = a_c * view.u + b_c * view.v;
  GraspCandidate& g = *out;
  g.tcp = Vec3d(xy.x(), xy.y(), tcp_z);
  g.yaw = view.yaw;
  g.opening = opening;
  g.object_width = width;
  g.clearance = clearance;
  g.centre_offset = (xy - footprint_centre).norm();
  g.grip_depth = grip;
  g.score = -width - params.centre_weight * g.centre_offset +
            params.clearance_weight * std::min(clearance, params.clearance_cap);
  return "";
}

// The rim of a hollow object, as its cloud shows it.
struct Rim {
  double top = 0;      // metres, the highest point's z
  double r_inner = 0;  // metres from the ring's centre: its inner radius (a low quantile)
  double band = 0;     // metres: the rim band used, rim_band or less for a shallow object
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // the ring's centre (xy)
};

// The centre of a circle fitted to the points' xy by algebraic least squares (x^2 + y^2 + D x +
// E y + F = 0, linear in D, E, F): a rim seen only in part, or a mug whose handle pulls the
// footprint's extents off centre, still gives the ring's own centre. Falls back to `fallback`
// when the fit is degenerate (fewer than 3 points, or collinear). xy (K) points.
Eigen::Vector2d circle_centre(const std::vector<Eigen::Vector2d>& xy,
                              const Eigen::Vector2d& fallback) {
  if (xy.size() < 3) return fallback;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const Eigen::Vector2d& p : xy) {
    const Eigen::Vector2d d = p - fallback;  // relative to a nearby point: better conditioned
    const Eigen::Vector3d row(d.x(), d.y(), 1);
    ata += row * row.transpose();
    atb -= row * d.squaredNorm();
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success || std::abs(ata.determinant()) < 1e-18) return fallback;
  const Eigen::Vector3d def = ldlt.solve(atb);
  const Eigen::Vector2d c = fallback + Eigen::Vector2d(-def.x() / 2, -def.y() / 2);
  return c.allFinite() && (c - fallback).norm() < 0.1 ? c : fallback;
}

// Whether the object looks hollow seen from above: the points within rim_band of its top form a
// ring (few of them near the middle, where a solid top would have as many as
// anywhere), spread around it (a partial view still shows the rim's top face all round), and
// there are clearly lower points inside the ring (the cavity's wall or floor). A solid top, a
// box's or a cylinder's, fills the disc and fails the ring test.
// The ring's centre is fitted to the band's points (circle_centre). object (N, 3), N >= 1;
// footprint_centre (xy). Fills *rim when hollow.
bool find_rim(const Mat& object, const Eigen::Vector2d& footprint_centre, const GraspParams& params,
              Rim* rim) {
  double top = -kInf;
  for (Index i = 0; i < object.rows(); ++i) top = std::max(top, static_cast<double>(object(i, 2)));
  // A shallow bowl (2 cm) has its floor within two bands of the rim: the band shrinks with the
  // height so that the cavity still shows below it.
  const double band = std::min(params.rim_band, top / 4);
  std::vector<Eigen::Vector2d> band_xy;  // (K) the band points' xy
  for (Index i = 0; i < object.rows(); ++i)
    if (object(i, 2) >= top - band) band_xy.emplace_back(object(i, 0), object(i, 1));
  const Eigen::Vector2d centre = circle_centre(band_xy, footprint_centre);
  std::vector<double> radii;  // (K) band points' distances from the centre
  constexpr int kSectors = 8;
  std::array<int, kSectors> sector{};
  for (const Eigen::Vector2d& p : band_xy) {
    const Eigen::Vector2d d = p - centre;
    radii.push_back(d.norm());
    const double t = std::atan2(d.y(), d.x()) + kPi;  // [0, 2 pi]
    ++sector[static_cast<std::size_t>(
        std::min(kSectors - 1, static_cast<int>(t / (2 * kPi) * kSectors)))];
  }
  if (static_cast<int>(radii.size()) < 4 * params.min_band_points) return false;
  std::sort(radii.begin(), radii.end());
  // Quantiles, not extremes: a stray point inside the ring must not close it.
  const auto quantile = [&](double q) {
    return radii[static_cast<std::size_t>(q * static_cast<double>(radii.size() - 1))];
  };
  const double r_in = quantile(0.05), r_out = quantile(1.0);
  // A ring: its inner radius well away from the centre and the band narrow beside the radius.
  if (r_in < 0.5 * r_out || r_out - r_in > params.max_rim_width) return false;
  int filled = 0;
  for (const int c : sector) filled += c >= params.min_band_points ? 1 : 0;
  if (filled < kSectors * 3 / 4) return false;
  // The cavity: points clearly below the band and inside the ring's inner radius (a bowl's
  // sloped wall and floor; a mug's vertical inner wall lies about at that radius, about half of
  // its points inside it). A solid object's sides lie at or beyond the ring's outer radius.
  int inside = 0;
  for (Index i = 0; i < object.rows(); ++i) {
    if (object(i, 2) >= top - 2 * band) continue;
    const Eigen::Vector2d d = Eigen::Vector2d(object(i, 0), object(i, 1)) - centre;
    if (d.norm() < r_in) ++inside;
  }
  if (inside < params.min_band_points) return false;
  rim->top = top;
  rim->r_inner = r_in;
  rim->band = band;
  rim->centre = centre;
  return true;
}

// A rim grasp along the ray from the rim's centre at angle `theta` (radians, unwrapped: it picks
// the side). The wall is the run of strip points (under the fingers, from the fingertips up) that
// ends at the ray's outermost point, taken inwards while consecutive points lie within
// half the rim band of each other, so the far wall and the floor stay out of it. Returns "" and
// fills *out when feasible, else the reason. object (N, 3); others[j] (M_j, 3).
std::string evaluate_rim(const Mat& object, const std::vector<Mat>& others, const Rim& rim,
                         double theta, const GraspParams& params, GraspCandidate* out) {
  const Eigen::Vector2d& centre = rim.centre;
  const AxisView view(object, theta);
  const double a0 = view.u.dot(centre), b_c = view.v.dot(centre);
  const double half_depth = params.finger_depth / 2;
  // Shallow fingertips: a bowl's inner wall slopes inwards below the rim, towards the inside
  // finger.
  const double depth =
      std::min({params.rim_grip_depth, params.finger_length, params.depth_fraction * rim.top});
  const double tcp_z = std::max(rim.top - depth, params.table_clearance);
  const double grip = rim.top - tcp_z;
  if (grip < params.min_grip_depth - 1e-6)
    return fmt("rim: top %.3f m leaves a %.3f m grip above the table clearance, expected >= %.3f m",
               rim.top, grip, params.min_grip_depth);
  std::vector<double> along;  // (K) strip points' radial coordinates, on this side of the centre
  for (Index i = 0; i < object.rows(); ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    if (object(i, 2) < tcp_z || std::abs(view.b[s] - b_c) > half_depth + params.margin) continue;
    if (view.a[s] - a0 > 0) along.push_back(view.a[s]);
  }
  if (static_cast<int>(along.size()) < params.min_band_points)
    return fmt("rim: only %.0f observed points under the fingers, expected >= %.0f",
               static_cast<double>(along.size()), params.min_band_points);
  std::sort(along.begin(), along.end());
  const double a_hi = along.back();
  double a_lo = a_hi;
  for (auto it = along.rbegin() + 1; it != along.rend() && a_lo - *it <= rim.band / 2; ++it)
    a_lo = *it;
  const double width = a_hi - a_lo;
  if (width > params.max_rim_width)
    return fmt("rim: wall %.3f m thick along the ray, expected <= %.3f m", width,
               params.max_rim_width);
  // The wall must be the rim's: from the ray's outermost point inwards to about the ring's
  // inner radius (the strip's ends reach a little further in, where the ring curves away).
  if (a_hi - a0 < rim.r_inner)
    return fmt("rim: the ray's outermost point is %.3f m from the centre, inside the rim at %.3f m",
               a_hi - a0, rim.r_inner);
  double gap = 0;
  if (std::string why = fit_gap(width, params, &gap); !why.empty()) return "rim: " + why;
  if (const std::string why = check_hand(view, a_lo, a_hi, b_c, rim.top, tcp_z, gap, object, others,
                                         params, centre, out);
      !why.empty())
    return "rim: " + why;
  out->yaw = wrap_half(theta);
  out->rim = true;
  // Below every ordinary grasp; among rims, thin walls and room around the hand first.
  out->score = -params.rim_penalty - width +
               params.clearance_weight * std::min(out->clearance, params.clearance_cap);
  return "";
}

}  // namespace

GraspResult plan_grasps(const Mat& object, const std::vector<Mat>& others,
                        const sim::TableSpec& table, const GraspParams& params) {
  table.validate();
  params.validate();
  check_cloud(object, "object cloud", false);
  for (std::size_t j = 0; j < others.size(); ++j)
    check_cloud(others[j], "other cloud " + std::to_string(j), true);

  GraspResult result;
  const double minor = minor_axis(object);
  result.minor_yaw = minor;
  const auto [lo0, hi0] = extent(object, dir(minor));
  const auto [lo1, hi1] = extent(object, dir(minor + kPi / 2));
  const Eigen::Vector2d centre =
      dir(minor) * (lo0 + hi0) / 2 + dir(minor + kPi / 2) * (lo1 + hi1) / 2;
  result.footprint_centre = Vec3d(centre.x(), centre.y(), 0);

  // Sideways shifts: centred first, then alternating sides, nearest first.
  std::vector<double> offsets{0};
  for (int k = 1; k <= params.num_offsets; ++k) {
    offsets.push_back(-k * params.offset_step);
    offsets.push_back(k * params.offset_step);
  }
  for (const double yaw : candidate_yaws(minor, params.num_yaws)) {
    const AxisView view(object, yaw);
    for (const double shift : offsets) {
      // A shifted finger must still lie wholly on the object's face.
      if (shift != 0 && std::abs(shift) + params.finger_depth / 2 > (view.b_hi - view.b_lo) / 2)
        continue;
      GraspCandidate g;
      const std::string why = evaluate(view, shift, object, others, params, centre, &g);
      if (why.empty())
        result.candidates.push_back(g);
      else
        result.rejected.push_back({yaw, shift, why});
    }
  }
  // Rim grasps, after every ordinary candidate (their rejections follow the ordinary ones).
  Rim rim;
  if (params.rim_grasps && find_rim(object, centre, params, &rim)) {
    for (int k = 0; k < params.num_rim_rays; ++k) {
      const double theta = minor + 2 * kPi * k / params.num_rim_rays;
      GraspCandidate g;
      const std::string why = evaluate_rim(object, others, rim, theta, params, &g);
      if (why.empty())
        result.candidates.push_back(g);
      else
        result.rejected.push_back({wrap_half(theta), 0, why});
    }
  }
  std::stable_sort(
      result.candidates.begin(), result.candidates.end(),
      [](const GraspCandidate& x, const GraspCandidate& y) { return x.score > y.score; });
  return result;
}

}  // namespace nerp::plan
