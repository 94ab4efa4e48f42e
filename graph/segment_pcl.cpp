#include "graph/segment_pcl.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "graph/pcl_clustering.h"

namespace nerp::graph {
namespace {

void check_range(const char* name, double v, double lo, double hi) {
  NERP_CHECK(std::isfinite(v) && v >= lo && v <= hi,
             std::string("PclSegmentationParams.") + name + ": expected a value in [" +
                 std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
}

// Mean chromaticity (r, g, b) / (r + g + b) of a cluster's points.
Eigen::Vector3d chromaticity(const ObservedCloud& cloud, const std::vector<int>& cluster) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const int i : cluster) {
    const Eigen::Vector3d c = cloud.rgb.row(i).transpose().cast<double>();
    sum += c / std::max(1e-6, c.sum());
  }
  return sum / static_cast<double>(cluster.size());
}

// Smallest distance between a point of a and a point of b.
double gap(const ObservedCloud& cloud, const std::vector<int>& a, const std::vector<int>& b) {
  double best = INFINITY;
  for (const int i : a)
    for (const int j : b)
      best = std::min(
          best, static_cast<double>((cloud.points.row(i) - cloud.points.row(j)).squaredNorm()));
  return std::sqrt(best);
}

// Step 5 (segment_pcl.h): pieces join the nearest larger cluster of their colour. Smallest
// pieces first, each looking at the clusters as they stand then; deterministic.
void attach_pieces(const ObservedCloud& cloud, const PclSegmentationParams& p,
                   std::vector<std::vector<int>>& clusters) {
  if (p.attach_max_points <= 0 || clusters.size() < 2) return;
  std::vector<std::size_t> order(clusters.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return clusters[a].size() < clusters[b].size();
  });
  std::vector<bool> gone(clusters.size(), false);
  std::vector<Eigen::Vector3d> hues;  // each cluster's, updated when a piece joins it
  for (const std::vector<int>& c : clusters) hues.push_back(chromaticity(cloud, c));
  for (const std::size_t k : order) {
    std::vector<int>& piece = clusters[k];
    if (static_cast<int>(piece.size()) > p.attach_max_points) break;
    const Eigen::Vector3d& hue = hues[k];
    std::size_t into = clusters.size();
    double nearest = p.attach_distance;
    for (std::size_t j = 0; j < clusters.size(); ++j) {
      if (j == k || gone[j] || clusters[j].size() <= piece.size()) continue;
      if ((hues[j] - hue).norm() > p.chroma_tolerance) continue;
      const double d = gap(cloud, piece, clusters[j]);
      if (d <= nearest) {
        nearest = d;
        into = j;
      }
    }
    if (into == clusters.size()) continue;
    std::vector<int>& big = clusters[into];
    big.insert(big.end(), piece.begin(), piece.end());
    std::sort(big.begin(), big.end());
    hues[into] = chromaticity(cloud, big);
    piece.clear();
    gone[k] = true;
  }
  std::erase_if(clusters, [](const std::vector<int>& c) { return c.empty(); });
  // Ordered by their lowest point index, as without the step.
  std::sort(clusters.begin(), clusters.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a[0] < b[0]; });
}

}  // namespace

void PclSegmentationParams::validate() const {
  check_range("plane_distance", plane_distance, 1e-5, 0.5);
  check_range("plane_eps_angle_deg", plane_eps_angle_deg, 0.01, 45);
  check_range("plane_iterations", plane_iterations, 1, 1e6);
  check_range("min_height", min_height, 0, 0.5);
  check_range("crop_sigmas", crop_sigmas, 0, 100);
  check_range("cluster_tolerance", cluster_tolerance, 1e-4, 0.5);
  check_range("voxel_size", voxel_size, 0, cluster_tolerance / (2 * std::sqrt(3.0)));
  check_range("min_cluster_size", min_cluster_size, 1, 1e9);
  check_range("max_cluster_size", max_cluster_size, min_cluster_size, 2e9);
  check_range("chroma_tolerance", chroma_tolerance, 0, 2);
  check_range("dark_value", dark_value, 0, 1);
  check_range("attach_max_points", attach_max_points, 0, 1e9);
  check_range("attach_distance", attach_distance, 0, 0.5);
}

PclSegmentationParams PclSegmentationParams::from_config(const Config& c) {
  PclSegmentationParams p;
  p.plane_distance = c.get_double("plane_distance", p.plane_distance, 1e-5, 0.5);
  p.plane_eps_angle_deg = c.get_double("plane_eps_angle_deg", p.plane_eps_angle_deg, 0.01, 45);
  p.plane_iterations = c.get_int("plane_iterations", p.plane_iterations, 1, 1'000'000);
  p.min_height = c.get_double("min_height", p.min_height, 0, 0.5);
  p.crop_sigmas = c.get_double("crop_sigmas", p.crop_sigmas, 0, 100);
  p.cluster_tolerance = c.get_double("cluster_tolerance", p.cluster_tolerance, 1e-4, 0.5);
  p.voxel_size = c.get_double("voxel_size", p.voxel_size, 0, 0.5);
  p.min_cluster_size = c.get_int("min_cluster_size", p.min_cluster_size, 1);
  p.max_cluster_size = c.get_int("max_cluster_size", p.max_cluster_size, 1);
  p.colour_split = c.get_bool("colour_split", p.colour_split);
  p.chroma_tolerance = c.get_double("chroma_tolerance", p.chroma_tolerance, 0, 2);
  p.dark_value = c.get_double("dark_value", p.dark_value, 0, 1);
  p.attach_max_points = c.get_int("attach_max_points", p.attach_max_points, 0);
  p.attach_distance = c.get_double("attach_distance", p.attach_distance, 0, 0.5);
  p.validate();  // cross-field: max_cluster_size >= min_cluster_size
  return p;
}

std::vector<Segment> segment_pcl(const ObservedCloud& cloud, const PclSegmentationParams& params,
                                 PclSegmentationStats* stats) {
  validate(cloud, "segment_pcl: cloud");
  params.validate();
  // Mat is row-major float, exactly the (n, 3) raw layout pcl_cluster takes.
  const detail::PclClusteringParams p{static_cast<float>(params.plane_distance),
                                      static_cast<float>(params.plane_eps_angle_deg),
                                      params.plane_iterations,
                                      static_cast<float>(params.min_height),
                                      static_cast<float>(params.crop_sigmas),
                                      static_cast<float>(params.cluster_tolerance),
                                      static_cast<float>(params.voxel_size),
                                      params.min_cluster_size,
                                      params.max_cluster_size,
                                      params.colour_split,
                                      static_cast<float>(params.chroma_tolerance),
                                      static_cast<float>(params.dark_value)};
  detail::PclClusteringResult r = detail::pcl_cluster(cloud.points.data(), cloud.rgb.data(),
                                                      static_cast<std::size_t>(cloud.size()), p);
  if (stats) {
    stats->plane_found = r.plane_found;
    stats->plane = Eigen::Vector4f(r.plane[0], r.plane[1], r.plane[2], r.plane[3]);
    stats->plane_inliers = r.plane_inliers;
    stats->plane_sigma = r.plane_sigma;
    stats->crop_height = r.crop_height;
    stats->num_above = r.num_above;
    stats->num_voxels = r.num_voxels;
    stats->num_euclidean_clusters = r.num_euclidean_clusters;
  }
  attach_pieces(cloud, params, r.clusters);
  std::vector<Segment> out;
  out.reserve(r.clusters.size());
  for (auto& cl : r.clusters) out.push_back(make_segment(cloud, std::move(cl)));
  return out;
}

}  // namespace nerp::graph
