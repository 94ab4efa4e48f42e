#include "graph/pcl_clustering.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/conditional_euclidean_clustering.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <functional>
#include <unordered_map>

namespace nerp::graph::detail {
namespace {

using Point = pcl::PointXYZRGB;
using Cloud = pcl::PointCloud<Point>;

// RANSAC needs far fewer points than a full camera frame to find the table (it is most of the
// view); a fixed stride keeps it deterministic and ~10x faster on 640x480 frames.
constexpr std::size_t kMaxPlanePoints = 30000;

std::uint8_t to_byte(float c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

// Lambert shading scales an object's colour by one factor per point, so chromaticity
// (r, g, b) / (r + g + b) is the same on a lit and a shaded face of one object, while two
// objects of different hue differ in it. That is what makes it usable to split touching
// objects where plain RGB distance would also split the faces of one object.
struct ColourJoin {
  float tolerance_sq, dark;
  bool operator()(const Point& a, const Point& b, float /*squared_distance*/) const {
    const float ma = std::max({a.r, a.g, a.b}) / 255.0f, mb = std::max({b.r, b.g, b.b}) / 255.0f;
    const bool dark_a = ma < dark, dark_b = mb < dark;
    if (dark_a || dark_b) return dark_a && dark_b;  // chromaticity of near-black is noise
    const float sa = float(a.r) + a.g + a.b, sb = float(b.r) + b.g + b.b;
    const float dr = a.r / sa - b.r / sb, dg = a.g / sa - b.g / sb, db = a.b / sa - b.b / sb;
    return dr * dr + dg * dg + db * db <= tolerance_sq;
  }
};

// Points closer than `tolerance` to each other, found on a grid of cells a little wider than
// it (a point's neighbours lie in its own cell and the 26 around it). The distance test is the
// kd-tree's (FLANN's L2_Simple: d² accumulated over x, y, z in float, strictly below the float
// tolerance², as pcl::KdTreeFLANN::radiusSearch passes it), so the grid links exactly the pairs
// the tree would, without building and walking a tree per cluster (the radius searches were a
// quarter of a planning decision).
class RadiusGrid {
 public:
  RadiusGrid(const Cloud& cloud, double tolerance)
      : cloud_(cloud),
        // A float distance just under the tolerance can be a hair over it exactly: cells
        // 0.1% wider keep every such pair within one cell of each other.
        inv_cell_(1.0 / (tolerance * 1.001)),
        tol2_(static_cast<float>(tolerance * tolerance)) {
    cell_of_.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Point& q = cloud[i];
      cell_of_[i] = {cell(q.x), cell(q.y), cell(q.z)};
      cells_[key(cell_of_[i][0], cell_of_[i][1], cell_of_[i][2])].push_back(static_cast<int>(i));
    }
  }

  // visit(j, d²) for every j != i with d²(i, j) < tolerance², cell by cell.
  template <typename F>
  void neighbours(int i, F&& visit) const {
    const Point& a = cloud_[static_cast<std::size_t>(i)];
    const auto& c = cell_of_[static_cast<std::size_t>(i)];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const int j : it->second) {
            if (j == i) continue;
            const Point& b = cloud_[static_cast<std::size_t>(j)];
            float d = 0.0f, diff = a.x - b.x;
            d += diff * diff;
            diff = a.y - b.y;
            d += diff * diff;
            diff = a.z - b.z;
            d += diff * diff;
            if (d < tol2_) visit(j, d);
          }
        }
  }

 private:
  int cell(float x) const { return static_cast<int>(std::floor(double(x) * inv_cell_)); }
  static std::uint64_t key(int x, int y, int z) {
    auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
    return u(x) | u(y) << 21 | u(z) << 42;
  }

  const Cloud& cloud_;
  double inv_cell_;
  float tol2_;
  std::vector<std::array<int, 3>> cell_of_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

// Connected components of "closer than tolerance and join(a, b)" (join: null = always), as
// PCL's Euclidean and conditional Euclidean clustering grow them (a seed, then everything
// reachable); each component sorted ascending, in the order of their smallest index.
//   requires: join symmetric (ColourJoin is), so the components do not depend on the order.
template <typename Join>
std::vector<pcl::Indices> grid_components(const Cloud& cloud, double tolerance, const Join* join) {
  const RadiusGrid grid(cloud, tolerance);
  std::vector<bool> processed(cloud.size(), false);
  std::vector<pcl::Indices> out;
  for (std::size_t seed = 0; seed < cloud.size(); ++seed) {
    if (processed[seed]) continue;
    pcl::Indices comp{static_cast<int>(seed)};
    processed[seed] = true;
    for (std::size_t k = 0; k < comp.size(); ++k) {
      const int i = comp[k];
      grid.neighbours(i, [&](int j, float d) {
        if (processed[static_cast<std::size_t>(j)]) return;
        if (join &&
            !(*join)(cloud[static_cast<std::size_t>(i)], cloud[static_cast<std::size_t>(j)], d))
          return;
        processed[static_cast<std::size_t>(j)] = true;
        comp.push_back(j);
      });
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(std::move(comp));
  }
  return out;
}

// RANSAC with PCL's refit on a fixed stride of at most kMaxPlanePoints of `cloud`: false when
// it finds no plane, else the raw coefficients (a, b, c, d, not normalised) and the inliers.
bool ransac_plane(const Cloud::Ptr& cloud, const PlaneFitParams& p, pcl::PointIndices& inliers,
                  pcl::ModelCoefficients& coeffs) {
  pcl::IndicesPtr sample(new pcl::Indices);
  const std::size_t stride = std::max<std::size_t>(1, cloud->size() / kMaxPlanePoints);
  for (std::size_t i = 0; i < cloud->size(); i += stride) sample->push_back(static_cast<int>(i));
  if (sample->size() < 3) return false;
  // PCL prints "Sample points too similar or collinear!" on stderr for each degenerate draw,
  // which RANSAC simply redraws; the callers check the result, so PCL's console messages are
  // only noise in an evaluation's log.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  pcl::SACSegmentation<Point> seg;
  seg.setOptimizeCoefficients(true);
  seg.setMethodType(pcl::SAC_RANSAC);
  if (p.use_axis) {
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setAxis(Eigen::Vector3f(p.axis[0], p.axis[1], p.axis[2]));
    seg.setEpsAngle(p.eps_angle_deg * static_cast<float>(M_PI) / 180.0f);
  } else {
    seg.setModelType(pcl::SACMODEL_PLANE);
  }
  seg.setDistanceThreshold(p.distance);
  seg.setMaxIterations(p.iterations);
  seg.setInputCloud(cloud);
  seg.setIndices(sample);
  seg.segment(inliers, coeffs);
  return !inliers.indices.empty() && coeffs.values.size() == 4;
}

// Fits the table plane: RANSAC restricted to planes whose normal is within eps of +z.
void fit_plane(const Cloud::Ptr& cloud, const PclClusteringParams& p, PclClusteringResult& out) {
  PlaneFitParams fit;
  fit.distance = p.plane_distance;
  fit.iterations = p.plane_iterations;
  fit.use_axis = true;
  fit.axis = {0, 0, 1};
  fit.eps_angle_deg = p.plane_eps_angle_deg;
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  if (!ransac_plane(cloud, fit, inliers, coeffs)) return;

  float a = coeffs.values[0], b = coeffs.values[1], c = coeffs.values[2], d = coeffs.values[3];
  const float norm = std::sqrt(a * a + b * b + c * c);
  if (!(norm > 0)) return;
  const float sign = c < 0 ? -1.0f : 1.0f;  // normal up, so "above" means positive distance
  a *= sign / norm, b *= sign / norm, c *= sign / norm, d *= sign / norm;
  // The optimisation step is unconstrained; reject a refit that tilted past the allowed angle.
  if (std::acos(std::min(1.0f, c)) > p.plane_eps_angle_deg * static_cast<float>(M_PI) / 180.0f)
    return;
  out.plane_found = true;
  out.plane = {a, b, c, d};
  out.plane_inliers = static_cast<int>(inliers.indices.size());
  // Depth noise of the table: 1.4826 * median |distance| estimates a Gaussian's sigma and
  // ignores the inlier band's outliers.
  std::vector<float> dist;
  dist.reserve(inliers.indices.size());
  for (int i : inliers.indices) {
    const Point& q = (*cloud)[i];
    dist.push_back(std::abs(a * q.x + b * q.y + c * q.z + d));
  }
  const auto mid = dist.begin() + static_cast<std::ptrdiff_t>(dist.size() / 2);
  std::nth_element(dist.begin(), mid, dist.end());
  out.plane_sigma = 1.4826f * *mid;
}

// One representative point per occupied voxel (the first in input order, so its colour is a
// real point's colour, never a blend across an object boundary), and each point's voxel.
// Neighbouring voxels' representatives are at most 2 sqrt(3) voxel sizes apart, so with
// voxel_size <= cluster_tolerance / (2 sqrt(3)) the voxel grid's connectivity survives.
struct Voxels {
  pcl::Indices rep;           // (V) representative point per voxel
  std::vector<int> voxel_of;  // (above.size()) voxel of each kept point
  std::vector<int> weight;    // (V) points per voxel
};

Voxels voxelise(const Cloud& cloud, const pcl::Indices& above, float size) {
  Voxels v;
  v.voxel_of.resize(above.size());
  if (size <= 0) {
    v.rep = above;
    for (std::size_t k = 0; k < above.size(); ++k) v.voxel_of[k] = static_cast<int>(k);
    v.weight.assign(above.size(), 1);
    return v;
  }
  std::unordered_map<std::uint64_t, int> index;
  index.reserve(above.size() / 4);
  auto cell = [size](float x) {  // 21 bits per axis: +-10 km at 1 cm, far beyond any table
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / size)) + (1 << 20)) &
           0x1FFFFF;
  };
  for (std::size_t k = 0; k < above.size(); ++k) {
    const Point& q = cloud[above[k]];
    const std::uint64_t key = cell(q.x) | cell(q.y) << 21 | cell(q.z) << 42;
    const auto [it, fresh] = index.emplace(key, static_cast<int>(v.rep.size()));
    if (fresh) {
      v.rep.push_back(above[k]);
      v.weight.push_back(0);
    }
    v.voxel_of[k] = it->second;
    ++v.weight[it->second];
  }
  return v;
}

// Splits one cluster of representatives (indices into `reps`) into parts of uniform
// chromaticity. Parts that weigh (in points) below min_cluster_size — edges, specks — go to the
// part of their nearest big-part representative, so the split never loses points; no big part
// at all means no split.
std::vector<pcl::Indices> colour_split(const Cloud::Ptr& reps, const std::vector<int>& weight,
                                       const pcl::Indices& cluster, const PclClusteringParams& p) {
  Cloud::Ptr sub(new Cloud);
  pcl::copyPointCloud(*reps, cluster, *sub);
  const ColourJoin join{p.chroma_tolerance * p.chroma_tolerance, p.dark_value};
  pcl::IndicesClusters parts;
  if (p.kdtree_reference) {
    pcl::ConditionalEuclideanClustering<Point> cec;
    cec.setInputCloud(sub);
    cec.setConditionFunction(std::function<bool(const Point&, const Point&, float)>(join));
    cec.setClusterTolerance(p.cluster_tolerance);
    cec.setMinClusterSize(1);
    cec.setMaxClusterSize(static_cast<int>(sub->size()));
    cec.segment(parts);
    // PCL grows each part in search order; the grid's are sorted: compare like with like.
    for (auto& part : parts) std::sort(part.indices.begin(), part.indices.end());
  } else {
    for (auto& comp : grid_components(*sub, p.cluster_tolerance, &join)) {
      parts.emplace_back();
      parts.back().indices = std::move(comp);
    }
  }

  std::vector<int> part_of(sub->size(), -1);
  pcl::IndicesPtr big_points(new pcl::Indices);
  int num_big = 0;
  for (const auto& part : parts) {
    long points = 0;
    for (int i : part.indices) points += weight[cluster[i]];
    if (points < p.min_cluster_size) continue;
    for (int i : part.indices) part_of[i] = num_big;
    big_points->insert(big_points->end(), part.indices.begin(), part.indices.end());
    ++num_big;
  }
  if (num_big <= 1) return {cluster};

  pcl::search::KdTree<Point> tree;
  tree.setInputCloud(sub, big_points);
  pcl::Indices nearest(1);
  std::vector<float> dist(1);
  std::vector<int> small;
  for (std::size_t i = 0; i < sub->size(); ++i)
    if (part_of[i] < 0) small.push_back(static_cast<int>(i));
  for (int i : small) {
    if (tree.nearestKSearch((*sub)[i], 1, nearest, dist) == 1) part_of[i] = part_of[nearest[0]];
  }
  std::vector<pcl::Indices> out(num_big);
  for (std::size_t i = 0; i < sub->size(); ++i)
    if (part_of[i] >= 0) out[part_of[i]].push_back(cluster[i]);
  return out;
}

}  // namespace

PclClusteringResult pcl_cluster(const float* xyz, const float* rgb, std::size_t n,
                                const PclClusteringParams& p) {
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Point& q = (*cloud)[i];
    q.x = xyz[3 * i], q.y = xyz[3 * i + 1], q.z = xyz[3 * i + 2];
    q.r = to_byte(rgb[3 * i]), q.g = to_byte(rgb[3 * i + 1]), q.b = to_byte(rgb[3 * i + 2]);
  }

  PclClusteringResult out;
  fit_plane(cloud, p, out);
  const auto& [a, b, c, d] = out.plane;
  // Crop as low as the table's noise allows: bowl and mug floors sit only 3-8 mm above the
  // table, and a fixed 5 mm crop cut up to half of such an object's visible points.
  out.crop_height = std::max(p.min_height, p.crop_sigmas * out.plane_sigma);
  pcl::Indices above;
  for (std::size_t i = 0; i < n; ++i) {
    const Point& q = (*cloud)[i];
    if (a * q.x + b * q.y + c * q.z + d > out.crop_height) above.push_back(static_cast<int>(i));
  }
  out.num_above = static_cast<int>(above.size());
  if (above.empty()) return out;

  // Cluster the voxel representatives: a radius search per point is what costs here, and a
  // camera frame holds ~10x more points per square centimetre than connectivity needs.
  const Voxels vox = voxelise(*cloud, above, p.voxel_size);
  out.num_voxels = static_cast<int>(vox.rep.size());
  Cloud::Ptr reps(new Cloud);
  pcl::copyPointCloud(*cloud, vox.rep, *reps);
  std::vector<pcl::PointIndices> clusters;
  if (p.kdtree_reference) {
    pcl::search::KdTree<Point>::Ptr tree(new pcl::search::KdTree<Point>);
    tree->setInputCloud(reps);
    pcl::EuclideanClusterExtraction<Point> ec;
    ec.setClusterTolerance(p.cluster_tolerance);
    ec.setMinClusterSize(1);  // sizes count points, not representatives: filtered below
    ec.setMaxClusterSize(INT_MAX);
    ec.setSearchMethod(tree);
    ec.setInputCloud(reps);
    ec.extract(clusters);
  } else {
    for (auto& comp : grid_components<ColourJoin>(*reps, p.cluster_tolerance, nullptr)) {
      clusters.emplace_back();
      clusters.back().indices = std::move(comp);
    }
  }

  std::vector<pcl::Indices> rep_clusters;  // indices into reps
  auto points_in = [&](const pcl::Indices& rc) {
    long total = 0;
    for (int r : rc) total += vox.weight[r];
    return total;
  };
  for (const auto& cluster : clusters) {
    const long size = points_in(cluster.indices);
    if (size < p.min_cluster_size || size > p.max_cluster_size) continue;
    ++out.num_euclidean_clusters;
    if (!p.colour_split) {
      rep_clusters.push_back(cluster.indices);
      continue;
    }
    for (auto& part : colour_split(reps, vox.weight, cluster.indices, p))
      rep_clusters.push_back(std::move(part));
  }

  // Back from representatives to every point of their voxels.
  std::vector<int> cluster_of_voxel(vox.rep.size(), -1);
  for (std::size_t k = 0; k < rep_clusters.size(); ++k)
    for (int r : rep_clusters[k]) cluster_of_voxel[r] = static_cast<int>(k);
  out.clusters.resize(rep_clusters.size());
  for (std::size_t k = 0; k < above.size(); ++k) {
    const int cl = cluster_of_voxel[vox.voxel_of[k]];
    if (cl >= 0) out.clusters[cl].push_back(above[k]);  // `above` ascending: stays sorted
  }
  // Deterministic order independent of PCL's (size-sorted) output: by first index.
  std::sort(out.clusters.begin(), out.clusters.end(),
            [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return out;
}

PlaneFitResult pcl_fit_plane(const float* xyz, std::size_t n, const PlaneFitParams& p) {
  PlaneFitResult out;
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Point& q = (*cloud)[i];
    q.x = xyz[3 * i];
    q.y = xyz[3 * i + 1];
    q.z = xyz[3 * i + 2];
  }
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  if (!ransac_plane(cloud, p, inliers, coeffs)) return out;
  const float a = coeffs.values[0], b = coeffs.values[1], c = coeffs.values[2];
  const float norm = std::sqrt(a * a + b * b + c * c);
  if (!(norm > 0)) return out;
  out.found = true;
  out.plane = {a / norm, b / norm, c / norm, coeffs.values[3] / norm};
  return out;
}

}  // namespace nerp::graph::detail
