#pragma once
// `pcl` segmentation: what a real robot would do without the renderer's mask.
//
//  1. Table plane: RANSAC (pcl::SACSegmentation, SACMODEL_PERPENDICULAR_PLANE) restricted to
//     planes whose normal is within plane_eps_angle_deg of +z, so a large box top or a wall can
//     not be taken for the table.
//  2. Crop: keep points higher above that plane than max(min_height, crop_sigmas * sigma), sigma
//     the table's depth noise estimated from the RANSAC inliers (1.4826 * median |distance|).
//     Adaptive rather than a fixed ~5 mm: the floors of bowls and mugs are only 3-8 mm above the
//     table, so a fixed crop high enough for a noisy camera also cuts away every floor below
//     it, while a noise-free view needs only a thin crop (README, "Data and training,
//     measured"). It still costs every object its bottom crop height.
//  3. Euclidean clusters (pcl::EuclideanClusterExtraction, cluster_tolerance, min/max size in
//     points), on one representative point per voxel_size voxel for speed.
//  4. Touching objects: Euclidean clustering merges objects in contact into one cluster. Each
//     cluster is re-clustered with pcl::ConditionalEuclideanClustering, joining neighbours only
//     when their chromaticity (r, g, b) / (r + g + b) is within chroma_tolerance. Chromaticity,
//     not RGB: the renderer's (and a real camera's) Lambert shading scales an object's colour
//     per face, which RGB or HSV-value distance would take for an object boundary, while it
//     leaves chromaticity unchanged. Parts smaller than min_cluster_size join their nearest
//     big part, so the split loses no points. Chosen over pcl::RegionGrowingRGB because that
//     compares raw RGB (shading-sensitive) and needs per-point normals for nothing here.
//     Limits: touching objects of nearly the same hue stay merged (a height criterion could
//     split some of them; not done), and near-black points (max channel < dark_value) only
//     join each other.
//  5. Pieces: a segment of at most attach_max_points points whose nearest point is within
//     attach_distance of a larger segment and whose mean chromaticity is within
//     chroma_tolerance of that segment's joins it (the nearest such one). A mug's handle is
//     often seen apart from its body (the junction hidden, or under the crop), and a piece
//     becomes a node of its own that the planner moves and imagines apart from its object
//     (`nerp bench align` counts such pieces as split segments).
#include <string>
#include <vector>

#include "core/config.h"
#include "graph/observed_cloud.h"
#include "graph/segment.h"

namespace nerp::graph {

struct PclSegmentationParams {
  double plane_distance = 0.005;     // RANSAC inlier distance, metres
  double plane_eps_angle_deg = 5.0;  // tilt of the table normal allowed from +z
  int plane_iterations = 500;
  double min_height = 0.002;        // crop: at least this many metres above the plane
  double crop_sigmas = 4;           // crop: and at least this many table-noise sigmas
  double cluster_tolerance = 0.01;  // metres
  // Clustering runs on one point per voxel of this size (every point of a voxel follows its
  // representative): a camera frame is ~10x denser than connectivity needs, and the radius
  // searches are the cost. At most cluster_tolerance / (2 sqrt 3), so that neighbouring voxels
  // stay connected; 0 = cluster every point.
  double voxel_size = 0.0025;
  int min_cluster_size = 50;  // points; smaller clusters are noise
  int max_cluster_size = 10'000'000;
  bool colour_split = true;        // step 4
  double chroma_tolerance = 0.05;  // chromaticity distance joining two neighbours
  double dark_value = 0.08;        // max(r, g, b) below which chromaticity is not trusted
  int attach_max_points = 0;       // step 5: pieces of at most this many points; 0 = off
  double attach_distance = 0.02;   // step 5: metres from the piece to the larger segment

  // Throws nerp::Error naming the field and value when one is out of range.
  void validate() const;
  // Reads the keys above (same names) from a config section, defaults for absent keys.
  static PclSegmentationParams from_config(const Config& section);
};

struct PclSegmentationStats {
  bool plane_found = false;           // false: z = 0 of the table frame was used as the plane
  Eigen::Vector4f plane{0, 0, 1, 0};  // a x + b y + c z + d = 0, unit normal pointing up
  float plane_sigma = 0;              // estimated depth noise of the table, metres
  float crop_height = 0;              // the crop used, metres above the plane
  int plane_inliers = 0;              // among the RANSAC sample (at most ~30k points)
  int num_voxels = 0;                 // representatives clustered
  int num_above = 0;                  // points kept by the crop
  int num_euclidean_clusters = 0;     // before the colour split
};

// Segments the objects standing on the table. Instance ids in the cloud are ignored.
//   requires: cloud valid (see validate(ObservedCloud)); params valid.
//   ensures:  disjoint segments, each with >= params.min_cluster_size points and instance_id -1,
//             ordered by their lowest point index (deterministic for a given cloud).
std::vector<Segment> segment_pcl(const ObservedCloud& cloud, const PclSegmentationParams& params,
                                 PclSegmentationStats* stats = nullptr);

}  // namespace nerp::graph
