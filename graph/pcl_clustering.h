#pragma once
// The PCL edge of segment_pcl (graph/segment_pcl.h): table-plane RANSAC, crop above the plane,
// Euclidean clusters, and the colour split of touching objects.
//
// Internal to graph/. Its interface is std types and raw floats only, because
// pcl_clustering.cpp is compiled for baseline x86-64 like Debian's libpcl while the rest of
// nerp uses -march=native (see graph/CMakeLists.txt): no Eigen or PCL object may cross it.
#include <array>
#include <cstddef>
#include <vector>

namespace nerp::graph::detail {

struct PclClusteringParams {
  float plane_distance;       // RANSAC inlier distance to the table plane, metres
  float plane_eps_angle_deg;  // allowed tilt of the plane's normal from +z
  int plane_iterations;       // RANSAC iterations
  float min_height;           // points kept are at least this far above the plane, metres
  float crop_sigmas;          // ... and this many times the table's estimated depth noise
  float cluster_tolerance;    // Euclidean clustering neighbour distance, metres
  float voxel_size;           // clustering runs on one point per voxel this big; 0 = every point
  int min_cluster_size;       // smaller clusters are dropped (points)
  int max_cluster_size;
  bool colour_split;       // split clusters whose parts differ in chromaticity
  float chroma_tolerance;  // max chromaticity distance between joined neighbours
  float dark_value;        // max(r, g, b) below this: chromaticity unreliable, "dark" point
  // Neighbours for the clustering: false (default) a grid of cells cluster_tolerance wide;
  // true PCL's kd-tree (FLANN), the reference the grid is tested against
  // (tests/graph/segment_test.cpp). Both link the same pairs by the same float test.
  bool kdtree_reference = false;
};

struct PclClusteringResult {
  bool plane_found = false;
  std::array<float, 4> plane{0, 0, 1, 0};  // a x + b y + c z + d = 0, unit normal, c > 0
  int plane_inliers = 0;
  float plane_sigma = 0;           // robust std of the inliers' distance to the plane (depth noise)
  float crop_height = 0;           // the crop used: max(min_height, crop_sigmas * plane_sigma)
  int num_above = 0;               // points kept above the plane
  int num_voxels = 0;              // points the clustering ran on
  int num_euclidean_clusters = 0;  // before the colour split (of >= min_cluster_size)
  std::vector<std::vector<int>> clusters;  // indices into the input, each sorted ascending
};

// xyz: (n, 3) row-major table-frame points; rgb: (n, 3) row-major colours in [0, 1].
//   requires: n > 0, finite values (checked by the caller).
//   ensures:  clusters are disjoint and each has min..max_cluster_size points; when no plane is
//             found, all points with z > min_height are clustered (the table frame's z = 0
//             stands in for the plane).
PclClusteringResult pcl_cluster(const float* xyz, const float* rgb, std::size_t n,
                                const PclClusteringParams& params);

// The dominant plane of a cloud in any frame (graph/table_estimate.h): RANSAC over at most ~30k
// of the points (a fixed stride, so deterministic) with PCL's refit, for SACMODEL_PLANE, or for
// SACMODEL_PERPENDICULAR_PLANE within eps_angle_deg of `axis` when use_axis.
struct PlaneFitParams {
  float distance = 0.005f;  // inlier distance, metres
  int iterations = 500;
  bool use_axis = false;
  std::array<float, 3> axis{0, 0, 1};
  float eps_angle_deg = 30;
};
struct PlaneFitResult {
  bool found = false;
  std::array<float, 4> plane{0, 0, 1, 0};  // a x + b y + c z + d = 0, unit normal, sign as fitted
};
// xyz: (n, 3) row-major. requires: finite values (checked by the caller).
PlaneFitResult pcl_fit_plane(const float* xyz, std::size_t n, const PlaneFitParams& params);

}  // namespace nerp::graph::detail
