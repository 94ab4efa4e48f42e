#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/config.h"
#include "core/error.h"
#include "graph/pcl_clustering.h"
#include "graph/segmentation.h"
#include "graph/segmentation_iou.h"
#include "graph_test_util.h"
#include "synthetic_scene.h"

namespace nerp::graph {
namespace {

using test::error_of;
using test::SceneOptions;
using test::Solid;
using test::SolidSpec;

void print_ious(const char* scene, const std::vector<ObjectIou>& ious) {
  std::printf("[ pcl IoU ] %-28s", scene);
  for (const auto& o : ious) std::printf(" id%d=%.3f", o.instance_id, o.iou);
  std::printf("  mean=%.3f\n", mean_iou(ious));
}

// Two boxes of different colours pressed face to face, plus a free-standing cylinder.
std::vector<SolidSpec> touching_pair() {
  return {
      {Solid::kBox, -0.03f, 0.0f, 0.0f, 0.06f, 0.06f, 0.08f, {0.80f, 0.15f, 0.10f}, 1},
      {Solid::kBox, 0.03f, 0.0f, 0.0f, 0.06f, 0.08f, 0.10f, {0.10f, 0.30f, 0.80f}, 2},
      {Solid::kCylinder, 0.0f, 0.15f, 0.0f, 0.06f, 0.06f, 0.07f, {0.20f, 0.70f, 0.20f}, 3},
  };
}

TEST(OracleSegmentation, GroupsByInstanceIdAndDropsTheTable) {
  Rng rng = Rng(1).split("oracle");
  const ObservedCloud cloud = test::make_scene(test::five_objects(), rng);
  const auto segments = segment_oracle(cloud);
  ASSERT_EQ(segments.size(), 5u);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    EXPECT_EQ(segments[s].instance_id, static_cast<int>(s) + 1);
    EXPECT_EQ(segments[s].points.rows(), static_cast<Index>(segments[s].indices.size()));
    for (std::int32_t i : segments[s].indices) ASSERT_EQ(cloud.ids[i], segments[s].instance_id);
  }
  for (const auto& o : segmentation_iou(cloud.ids, segments)) EXPECT_DOUBLE_EQ(o.iou, 1.0);

  EXPECT_EQ(segment_oracle(cloud, 1'000'000).size(), 0u);
}

TEST(OracleSegmentation, NeedsInstanceIds) {
  Rng rng(2);
  ObservedCloud cloud = test::make_scene(test::five_objects(), rng);
  cloud.ids.clear();
  EXPECT_NE(error_of([&] { segment_oracle(cloud); }).find("segment_oracle: cloud.ids"),
            std::string::npos);
}

TEST(PclSegmentation, SeparatedObjects) {
  Rng rng = Rng(3).split("separated");
  const ObservedCloud cloud = test::make_scene(test::five_objects(), rng);
  PclSegmentationStats stats;
  const auto segments = segment_pcl(cloud, {}, &stats);
  EXPECT_TRUE(stats.plane_found);
  EXPECT_NEAR(stats.plane(2), 1.0f, 1e-4f);
  EXPECT_NEAR(stats.plane(3), 0.0f, 1e-3f);
  EXPECT_EQ(segments.size(), 5u);
  const auto ious = segmentation_iou(cloud.ids, segments);
  print_ious("five separated", ious);
  for (const auto& o : ious) EXPECT_GT(o.iou, 0.9) << "object " << o.instance_id;
  for (const auto& s : segments) EXPECT_EQ(s.instance_id, -1);
}

TEST(PclSegmentation, ColourSplitSeparatesTouchingObjects) {
  Rng rng = Rng(4).split("touching");
  const ObservedCloud cloud = test::make_scene(touching_pair(), rng);

  PclSegmentationParams no_split;
  no_split.colour_split = false;
  const auto merged = segment_pcl(cloud, no_split);
  EXPECT_EQ(merged.size(), 2u);  // the pair is one Euclidean cluster
  print_ious("touching, no colour split", segmentation_iou(cloud.ids, merged));

  PclSegmentationStats stats;
  const auto segments = segment_pcl(cloud, {}, &stats);
  EXPECT_EQ(stats.num_euclidean_clusters, 2);
  EXPECT_EQ(segments.size(), 3u);
  const auto ious = segmentation_iou(cloud.ids, segments);
  print_ious("touching, colour split", ious);
  for (const auto& o : ious) EXPECT_GT(o.iou, 0.9) << "object " << o.instance_id;
}

// Step 5: a small piece 1.5 cm from a box, of the box's colour (its handle), joins it; a piece
// as small and as near of another colour stays an object of its own.
TEST(PclSegmentation, PiecesOfAnObjectsColourJoinIt) {
  Rng rng = Rng(5).split("pieces");
  const std::vector<SolidSpec> scene{
      {Solid::kBox, 0.0f, 0.0f, 0.0f, 0.08f, 0.08f, 0.10f, {0.80f, 0.15f, 0.10f}, 1},
      {Solid::kBox, 0.06f, 0.0f, 0.0f, 0.01f, 0.02f, 0.03f, {0.80f, 0.15f, 0.10f}, 1},
      {Solid::kBox, -0.06f, 0.0f, 0.0f, 0.01f, 0.02f, 0.03f, {0.10f, 0.70f, 0.20f}, 2},
  };
  const ObservedCloud cloud = test::make_scene(scene, rng);
  PclSegmentationParams off;
  off.attach_max_points = 0;
  const auto apart = segment_pcl(cloud, off);
  ASSERT_EQ(apart.size(), 3u);  // 1.5 cm gaps: beyond the 1 cm cluster tolerance
  PclSegmentationParams on;
  on.attach_max_points = 200;
  const auto joined = segment_pcl(cloud, on);
  ASSERT_EQ(joined.size(), 2u);
  const auto ious = segmentation_iou(cloud.ids, joined);
  print_ious("a piece joins its object", ious);
  for (const auto& o : ious) EXPECT_GT(o.iou, 0.9) << "object " << o.instance_id;
  // The box with its piece: the object's own IoU rises from its body's share to nearly all.
  EXPECT_LT(segmentation_iou(cloud.ids, apart)[0].iou, 0.95);
  EXPECT_GT(ious[0].iou, 0.97);
  // Farther than attach_distance: apart again.
  on.attach_distance = 0.01;
  EXPECT_EQ(segment_pcl(cloud, on).size(), 3u);
  // Ordered by lowest point index, disjoint, every point once.
  std::vector<int> seen(static_cast<std::size_t>(cloud.size()), 0);
  for (std::size_t k = 0; k < joined.size(); ++k) {
    if (k > 0) {
      EXPECT_LT(joined[k - 1].indices[0], joined[k].indices[0]);
    }
    for (const std::int32_t i : joined[k].indices) seen[static_cast<std::size_t>(i)] += 1;
  }
  for (const int n : seen) ASSERT_LE(n, 1);
}

// The grid neighbour search (graph/pcl_clustering.cpp) against PCL's kd-tree, which it
// replaces: the same clusters, point for point, on scenes with touching objects, depth noise,
// with and without voxels, and on a cloud of random points where many pairs lie within float
// rounding of the tolerance.
TEST(PclSegmentation, GridClustersEqualTheKdTreeClusters) {
  const PclSegmentationParams defaults;
  auto compare = [&](const ObservedCloud& cloud, float voxel, const std::string& what) {
    detail::PclClusteringParams p{static_cast<float>(defaults.plane_distance),
                                  static_cast<float>(defaults.plane_eps_angle_deg),
                                  defaults.plane_iterations,
                                  static_cast<float>(defaults.min_height),
                                  static_cast<float>(defaults.crop_sigmas),
                                  static_cast<float>(defaults.cluster_tolerance),
                                  voxel,
                                  1,
                                  1 << 30,
                                  true,
                                  static_cast<float>(defaults.chroma_tolerance),
                                  static_cast<float>(defaults.dark_value)};
    const auto n = static_cast<std::size_t>(cloud.size());
    const auto grid = detail::pcl_cluster(cloud.points.data(), cloud.rgb.data(), n, p);
    p.kdtree_reference = true;
    const auto tree = detail::pcl_cluster(cloud.points.data(), cloud.rgb.data(), n, p);
    EXPECT_GT(grid.clusters.size(), 0u) << what;
    EXPECT_EQ(grid.num_euclidean_clusters, tree.num_euclidean_clusters) << what;
    EXPECT_EQ(grid.clusters, tree.clusters) << what;
  };
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    Rng rng = Rng(40 + seed).split("grid-vs-tree");
    SceneOptions options;
    options.noise = 0.0005 * static_cast<double>(seed);
    const ObservedCloud five = test::make_scene(test::five_objects(), rng, options);
    const ObservedCloud pair = test::make_scene(touching_pair(), rng, options);
    for (const float voxel : {0.0f, static_cast<float>(defaults.voxel_size)}) {
      compare(five, voxel, "five objects, seed " + std::to_string(seed));
      compare(pair, voxel, "touching pair, seed " + std::to_string(seed));
    }
  }
  // Random points above a flat table: a dense tangle of borderline pairs.
  Rng rng(99);
  ObservedCloud cloud = test::make_scene({}, rng);
  const Index table = cloud.size();
  const Index extra = 3000;
  ObservedCloud both;
  both.points.resize(table + extra, 3);
  both.rgb.resize(table + extra, 3);
  both.points.topRows(table) = cloud.points;
  both.rgb.topRows(table) = cloud.rgb;
  for (Index i = table; i < table + extra; ++i) {
    both.points.row(i) << static_cast<float>(rng.uniform(-0.1, 0.1)),
        static_cast<float>(rng.uniform(-0.1, 0.1)), static_cast<float>(rng.uniform(0.02, 0.12));
    both.rgb.row(i) << static_cast<float>(rng.uniform()), static_cast<float>(rng.uniform()),
        static_cast<float>(rng.uniform());
  }
  compare(both, 0.0f, "random points");
}

TEST(PclSegmentation, DepthNoise) {
  Rng rng = Rng(5).split("noise");
  SceneOptions options;
  options.noise = 0.001;  // 1 mm
  const ObservedCloud cloud = test::make_scene(test::five_objects(), rng, options);
  const auto segments = segment_pcl(cloud, {});
  EXPECT_EQ(segments.size(), 5u);
  const auto ious = segmentation_iou(cloud.ids, segments);
  print_ious("five separated, 1 mm noise", ious);
  for (const auto& o : ious) EXPECT_GT(o.iou, 0.85) << "object " << o.instance_id;

  Rng rng2 = Rng(5).split("noise touching");
  const ObservedCloud touching = test::make_scene(touching_pair(), rng2, options);
  const auto ious2 = segmentation_iou(touching.ids, segment_pcl(touching, {}));
  print_ious("touching, 1 mm noise", ious2);
  for (const auto& o : ious2) EXPECT_GT(o.iou, 0.85) << "object " << o.instance_id;
}

TEST(PclSegmentation, CropAdaptsToTheTableNoise) {
  // A 4 mm flat object (like a bowl's floor, 3-8 mm above the table) survives the crop on a
  // noise-free table; with 1 mm noise the crop rises to ~4 sigma and the table stays out.
  const std::vector<SolidSpec> flat = {
      {Solid::kBox, 0.0f, 0.0f, 0.0f, 0.08f, 0.08f, 0.004f, {0.8f, 0.6f, 0.1f}, 1}};
  Rng rng = Rng(8).split("crop");
  PclSegmentationStats stats;
  const ObservedCloud clean = test::make_scene(flat, rng);
  const auto segments = segment_pcl(clean, {}, &stats);
  EXPECT_LT(stats.plane_sigma, 5e-4f);
  EXPECT_FLOAT_EQ(stats.crop_height, 0.002f);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_GT(segmentation_iou(clean.ids, segments)[0].iou, 0.9);  // loses its bottom 2 mm

  SceneOptions options;
  options.noise = 0.001;
  const ObservedCloud noisy = test::make_scene(test::five_objects(), rng, options);
  EXPECT_EQ(segment_pcl(noisy, {}, &stats).size(), 5u);
  EXPECT_NEAR(stats.plane_sigma, 0.001f, 0.0002f);
  EXPECT_NEAR(stats.crop_height, 0.004f, 0.0008f);
}

TEST(PclSegmentation, IsDeterministic) {
  Rng rng = Rng(6).split("det");
  const ObservedCloud cloud = test::make_scene(touching_pair(), rng);
  const auto a = segment_pcl(cloud, {}), b = segment_pcl(cloud, {});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size(); ++s) EXPECT_EQ(a[s].indices, b[s].indices);
}

TEST(PclSegmentation, EmptyTableGivesNoSegments) {
  Rng rng(7);
  const ObservedCloud cloud = test::make_scene({}, rng);
  EXPECT_EQ(segment_pcl(cloud, {}).size(), 0u);
}

TEST(PclSegmentation, RejectsBadClouds) {
  ObservedCloud empty;
  empty.points.resize(0, 3);
  empty.rgb.resize(0, 3);
  EXPECT_NE(error_of([&] { segment_pcl(empty, {}); }).find("segment_pcl: cloud.points"),
            std::string::npos);

  ObservedCloud c;
  c.points = Mat::Zero(4, 3);
  c.rgb = Mat::Zero(3, 3);
  EXPECT_NE(error_of([&] { segment_pcl(c, {}); }).find("cloud.rgb: expected (4, 3)"),
            std::string::npos);
  c.rgb = Mat::Zero(4, 3);
  c.points(2, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(error_of([&] { segment_pcl(c, {}); }).find("row 2 is not finite"), std::string::npos);
  c.points(2, 1) = 0;
  c.rgb(1, 0) = 2;
  EXPECT_NE(error_of([&] { segment_pcl(c, {}); }).find("cloud.rgb: row 1"), std::string::npos);
  c.rgb(1, 0) = 0;
  c.ids = {0, 1};
  EXPECT_NE(error_of([&] { segment_pcl(c, {}); }).find("cloud.ids: expected 4"), std::string::npos);
}

TEST(PclSegmentation, ParamsFromConfig) {
  const Config cfg = Config::parse(
      "method: pcl\npcl:\n  min_cluster_size: 80\n  cluster_tolerance: 0.02\n"
      "  attach_max_points: 150\n  attach_distance: 0.015\n",
      "seg.yaml");
  const SegmentationParams p = SegmentationParams::from_config(cfg);
  EXPECT_EQ(p.method, SegmentationMethod::kPcl);
  EXPECT_EQ(p.pcl.min_cluster_size, 80);
  EXPECT_DOUBLE_EQ(p.pcl.cluster_tolerance, 0.02);
  EXPECT_EQ(p.pcl.attach_max_points, 150);
  EXPECT_DOUBLE_EQ(p.pcl.attach_distance, 0.015);
  EXPECT_EQ(PclSegmentationParams{}.attach_max_points, 0);  // off unless a config asks
  cfg.check_unknown_keys();

  const Config bad = Config::parse("pcl:\n  min_cluster_size: 0\n", "seg.yaml");
  EXPECT_NE(error_of([&] {
              SegmentationParams::from_config(bad);
            }).find("seg.yaml: pcl.min_cluster_size"),
            std::string::npos);
  const Config bad_method = Config::parse("method: ucn\n", "seg.yaml");
  EXPECT_NE(error_of([&] { SegmentationParams::from_config(bad_method); }).find("method"),
            std::string::npos);

  PclSegmentationParams q;
  q.plane_eps_angle_deg = -1;
  EXPECT_NE(error_of([&] { q.validate(); }).find("plane_eps_angle_deg"), std::string::npos);
}

TEST(SegmentationIou, MergedAndSplitSegments) {
  const std::vector<std::int32_t> ids = {0, 1, 1, 1, 1, 2, 2, 0};
  auto seg = [](std::vector<std::int32_t> idx) {
    Segment s;
    s.indices = std::move(idx);
    return s;
  };
  // Segment 0 merges object 2 with half of object 1; segment 1 holds the other half.
  const auto ious = segmentation_iou(ids, {seg({1, 2, 5, 6}), seg({3, 4})});
  ASSERT_EQ(ious.size(), 2u);
  EXPECT_EQ(ious[0].instance_id, 1);
  EXPECT_EQ(ious[0].best_segment, 1);  // 2 / (4 + 2 - 2) beats 2 / (4 + 4 - 2)
  EXPECT_DOUBLE_EQ(ious[0].iou, 0.5);
  EXPECT_EQ(ious[1].best_segment, 0);
  EXPECT_DOUBLE_EQ(ious[1].iou, 0.5);
  EXPECT_NE(error_of([&] { segmentation_iou(ids, {seg({9})}); }).find("index 9"),
            std::string::npos);
}

}  // namespace
}  // namespace nerp::graph
