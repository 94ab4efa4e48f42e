#include "graph/segment_pcl.h"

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
  std::vector<Segment> out;
  out.reserve(r.clusters.size());
  for (auto& cl : r.clusters) out.push_back(make_segment(cloud, std::move(cl)));
  return out;
}

}  // namespace nerp::graph
