#include "plan/view_registration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace nerp::plan {
namespace {

// What one projected point says about a candidate translation.
enum class Vote { kConsistent, kContradicts, kUnknown };

// The pixel (row-major index) a camera-frame point falls on; false when it is behind the
// camera or outside the image. One rule for building the label images and for testing moved
// points against them, so that a point lands on the pixel it came from.
bool pixel_of(const sim::CameraIntrinsics& k, const Eigen::Vector3d& c, std::size_t* pixel) {
  if (c.z() <= 1e-6) return false;
  const long u = std::lround(k.fx * c.x() / c.z() + k.cx);
  const long v = std::lround(k.fy * c.y() / c.z() + k.cy);
  if (u < 0 || v < 0 || u >= k.width || v >= k.height) return false;
  *pixel =
      static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) + static_cast<std::size_t>(u);
  return true;
}

// A cloud's points moved into `img`'s camera (the caller transforms them once): a point is
// consistent when the camera saw the segment there at its depth, contradicted when the camera saw
// through it (something farther, or nothing) or saw another segment or the table at its depth,
// unknown when something nearer hides it or it falls outside the image.
struct Projector {
  const LabelImage* img;
  Eigen::Matrix3d rotation;     // table -> camera
  Eigen::Vector3d translation;  // table -> camera
  int segment;
  double tolerance;

  Projector(const LabelImage& i, int s, double tol) : img(&i), segment(s), tolerance(tol) {
    const Eigen::Isometry3d inv = i.view.pose.inverse(Eigen::Isometry);
    rotation = inv.linear();
    translation = inv.translation();
  }

  // point_cam: a point in this camera's frame; shift_cam: the translation in that frame.
  Vote vote(const Eigen::Vector3d& point_cam, const Eigen::Vector3d& shift_cam) const {
    const Eigen::Vector3d c = point_cam + shift_cam;
    std::size_t pix = 0;
    if (!pixel_of(img->view.camera, c, &pix)) return Vote::kUnknown;
    const double d = img->depth[pix];
    if (d <= 0) return Vote::kContradicts;  // the camera saw nothing where the point would be
    if (d < c.z() - tolerance) return Vote::kUnknown;      // hidden behind something nearer
    if (d > c.z() + tolerance) return Vote::kContradicts;  // seen through
    return img->label[pix] == segment ? Vote::kConsistent : Vote::kContradicts;
  }
};

// Evenly strided subset of at most n rows, as double.
std::vector<Eigen::Vector3d> subsample(const Mat& points, int n) {
  std::vector<Eigen::Vector3d> out;
  const Index rows = points.rows();
  if (rows == 0) return out;
  const Index take = std::min<Index>(rows, n);
  out.reserve(static_cast<std::size_t>(take));
  for (Index i = 0; i < take; ++i)
    out.push_back(points.row(i * rows / take).transpose().cast<double>());
  return out;
}

struct Score {
  double cost = 0;
  int votes = 0;
};

}  // namespace

RegistrationParams RegistrationParams::from_config(const Config& section) {
  RegistrationParams p;
  p.enabled = section.get_bool("enabled", p.enabled);
  p.window = section.get_double("window", p.window, 0.0, 0.5);
  p.coarse_step = section.get_double("coarse_step", p.coarse_step, 1e-4, 0.1);
  p.depth_tolerance = section.get_double("depth_tolerance", p.depth_tolerance, 1e-4, 0.1);
  p.unknown_cost = section.get_double("unknown_cost", p.unknown_cost, 0.0, 1.0);
  p.max_points = section.get_int("max_points", p.max_points, 1, 100000);
  p.min_votes = section.get_int("min_votes", p.min_votes, 1, 100000);
  return p;
}

LabelImage make_label_image(const graph::ObservedCloud& cloud,
                            const std::vector<graph::Segment>& segments, const ViewGeometry& view) {
  view.camera.validate();
  LabelImage img;
  img.view = view;
  const std::size_t n =
      static_cast<std::size_t>(view.camera.width) * static_cast<std::size_t>(view.camera.height);
  img.depth.assign(n, 0.0f);
  img.label.assign(n, -1);
  std::vector<int> owner(static_cast<std::size_t>(cloud.size()), -1);
  for (std::size_t s = 0; s < segments.size(); ++s)
    for (const std::int32_t i : segments[s].indices) {
      NERP_CHECK(i >= 0 && i < cloud.size(), "make_label_image: segment " + std::to_string(s) +
                                                 " has point index " + std::to_string(i) +
                                                 " outside the cloud (" +
                                                 std::to_string(cloud.size()) + " points)");
      owner[static_cast<std::size_t>(i)] = static_cast<int>(s);
    }
  const Eigen::Isometry3d table_to_camera = view.pose.inverse(Eigen::Isometry);
  for (Index i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d c =
        table_to_camera * Eigen::Vector3d(cloud.points.row(i).transpose().cast<double>());
    const double z = c.z();
    std::size_t p = 0;
    if (!pixel_of(view.camera, c, &p)) continue;
    if (img.depth[p] > 0 && img.depth[p] <= z) continue;  // keep the nearest (one per pixel)
    img.depth[p] = static_cast<float>(z);
    img.label[p] = owner[static_cast<std::size_t>(i)];
  }
  return img;
}

Registration register_translation(const LabelImage& current, int current_segment,
                                  const Mat& current_points, const LabelImage& target,
                                  int target_segment, const Mat& target_points, const Vec3& delta0,
                                  const RegistrationParams& params) {
  // The current cloud moved by +delta must agree with the target view; the target cloud moved
  // by -delta with the current view.
  const Projector into_target(target, target_segment, params.depth_tolerance);
  const Projector into_current(current, current_segment, params.depth_tolerance);
  std::vector<Eigen::Vector3d> a = subsample(current_points, params.max_points);
  std::vector<Eigen::Vector3d> b = subsample(target_points, params.max_points);
  for (auto& p : a) p = into_target.rotation * p + into_target.translation;
  for (auto& p : b) p = into_current.rotation * p + into_current.translation;
  const double total = static_cast<double>(a.size() + b.size());

  // The cost of a shift; a candidate is given up (kGivenUp) as soon as its running cost exceeds
  // `give_up` (a count of cost units): costs only grow, so it could no longer win the search
  // below, and most grid candidates stop after a few points.
  constexpr double kGivenUp = std::numeric_limits<double>::infinity();
  auto score = [&](const Eigen::Vector3d& delta, double give_up) {
    Score s;
    if (total == 0) return s;
    double cost = 0;
    auto tally = [&](const Projector& pr, const std::vector<Eigen::Vector3d>& pts,
                     const Eigen::Vector3d& shift_cam) {
      for (const Eigen::Vector3d& p : pts) {
        switch (pr.vote(p, shift_cam)) {
          case Vote::kConsistent:
            ++s.votes;
            break;
          case Vote::kContradicts:
            ++s.votes, cost += 1;
            break;
          case Vote::kUnknown:
            cost += params.unknown_cost;
            break;
        }
        if (cost > give_up) return false;
      }
      return true;
    };
    if (!tally(into_target, a, into_target.rotation * delta) ||
        !tally(into_current, b, -(into_current.rotation * delta))) {
      s.cost = kGivenUp;
      return s;
    }
    s.cost = cost / total;
    return s;
  };

  // Objects rest on the table and move in x, y: the search is planar. delta0.z is the two
  // partial views' difference in centroid height, not a motion, so it is not applied.
  Registration r;
  const Eigen::Vector3d d0(delta0.x(), delta0.y(), 0.0);
  r.delta0 = r.delta = delta0;
  const Score s0 = score(d0, kGivenUp);
  r.cost = r.cost0 = s0.cost;
  r.votes = s0.votes;

  // Coarse-to-fine grid search in x, y; ties go to the candidate nearer delta0 (a flat valley
  // along a symmetric object's silhouette must not drift).
  Eigen::Vector3d best = d0;
  double best_cost = s0.cost;
  int best_votes = s0.votes;
  double radius = params.window, step = params.coarse_step;
  for (int level = 0; level < 3 && radius > 0; ++level) {
    const Eigen::Vector3d centre = best;
    const int n = static_cast<int>(std::ceil(radius / step - 1e-9));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const Eigen::Vector3d cand = centre + Eigen::Vector3d(i * step, j * step, 0);
        // A candidate wins only with cost <= best_cost + 1e-12; 2e-12 leaves room for the
        // division's round-off, so giving up never changes the result.
        const Score s = score(cand, (best_cost + 2e-12) * total);
        const bool better =
            s.cost < best_cost - 1e-12 ||
            (s.cost <= best_cost + 1e-12 && (cand - d0).squaredNorm() < (best - d0).squaredNorm());
        if (better) best = cand, best_cost = s.cost, best_votes = s.votes;
      }
    radius = step;
    step /= 4;
  }
  if (best_votes < params.min_votes) return r;
  r.delta = Vec3(static_cast<float>(best.x()), static_cast<float>(best.y()), delta0.z());
  r.cost = best_cost;
  r.votes = best_votes;
  r.refined = true;
  return r;
}

}  // namespace nerp::plan
