#pragma once
// Perception for planning (Algorithm 1 lines 1, 6, 7): from a current and a target observation
// to the aligned scene graph, with every node's current and target cloud.
//
// The observations are whole camera clouds (graph::ObservedCloud, table frame). In simulation
// they carry the renderer's instance ids; perception-based planners never read them except
// through `node_object`, which stands for "the robot grasps the object under that segment" and
// is used only by the executor and by diagnostics.
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/tensor.h"
#include "graph/alignment.h"
#include "graph/scene_graph.h"
#include "graph/segmentation.h"
#include "graph/table_estimate.h"
#include "plan/view_registration.h"
#include "sim/table.h"

namespace nerp::plan {

enum class AlignmentMethod { kOracle, kFeatures };
// Where the planner's table (its frame and extents) comes from: perceived from the target view
// (a robot's only choice), or the simulator's true table (docs/design.md §15).
enum class TableSource { kEstimated, kTrue };

struct PerceptionParams {
  graph::SegmentationParams segmentation;                  // oracle | pcl
  AlignmentMethod alignment = AlignmentMethod::kFeatures;  // oracle: by instance id
  graph::AlignmentParams features;                         // the feature alignment's settings
  graph::NodePosition node_position;                       // centroid (the paper's) | top
  // Not in the paper: p_T of every node moved so that p_T - p_t is the translation the two
  // views agree on (plan/view_registration.h); needs both views' cameras.
  RegistrationParams registration;
  TableSource table = TableSource::kTrue;
  graph::TableEstimateParams table_estimate;  // table: estimated

  // Keys: segmentation.{method, oracle_min_points, pcl.*}, alignment (oracle|features),
  // features.{max_cost, ...}, node_position (centroid|top), top_band, registration.*,
  // table (estimated|true), table_estimate.*. Throws nerp::Error naming the file and key.
  static PerceptionParams from_config(const Config& section);
};

// Whether the settings read the renderer's instance ids (oracle segmentation or alignment),
// which only simulated views carry.
bool needs_instance_ids(const PerceptionParams& params);

struct Perceived {
  std::vector<graph::Segment> current_segments, target_segments;
  graph::Alignment alignment;      // which current segment is which target segment
  graph::SceneGraph graph;         // nodes (n, 6) = [p_t, p_T], node -> segments
  std::vector<Mat> clouds;         // (n) node i's current cloud (P_i, 3), table frame
  std::vector<Mat> target_clouds;  // (n) node i's target cloud (Q_i, 3)
  // (n) scene object index (instance id - 1) of the majority of node i's current points, or -1
  // when the cloud has no ids. Simulation only: the executor's "object under the gripper".
  std::vector<int> node_object;
  // (n) node i's view registration (registration.enabled with both views' cameras), else empty.
  std::vector<Registration> registration;

  int num_nodes() const { return graph.num_nodes(); }
  // e = sum_i ||p_t,i - p_T,i|| over the nodes (Algorithm 1's ComputeError), metres.
  double error() const;
};

// requires: both clouds valid (graph::validate); oracle segmentation/alignment need ids.
// ensures: nodes in the order of alignment.matches; never throws on zero segments or unequal
//          counts (the graph is then smaller, possibly empty). Throws nerp::Error on bad clouds.
Perceived perceive(const graph::ObservedCloud& current, const graph::ObservedCloud& target,
                   const PerceptionParams& params);

// The target side of perception, segmented once: the target view does not change during an
// episode, so the runner segments it once and perceives every current view against it.
struct PerceivedTarget {
  std::vector<graph::Segment> segments;
  std::vector<int> ids;             // (segments) majority instance id, -1 when the cloud has no ids
  std::optional<LabelImage> image;  // with a view geometry and registration.enabled
};
// view: where the target observation was taken (null: unknown; no registration).
PerceivedTarget perceive_target(const graph::ObservedCloud& target, const PerceptionParams& params,
                                const ViewGeometry* view = nullptr);
// The same as perceive(current, target cloud, params) with the target segmented beforehand.
// view: where the current observation was taken; with target.image and registration.enabled
// every node's p_T is set to p_t + the registered translation.
Perceived perceive(const graph::ObservedCloud& current, const PerceivedTarget& target,
                   const PerceptionParams& params, const ViewGeometry* view = nullptr);

// The table the planner plans on: its extents, and its frame in the observation's frame.
struct PerceivedTable {
  sim::TableSpec spec;  // size_x, size_y (thickness as the simulator's)
  Eigen::Isometry3d frame_from_table = Eigen::Isometry3d::Identity();
  int inliers = 0;  // the plane's points (0: not estimated)
};
// The table seen in `cloud` (graph::estimate_table on its points). base: the rotation from the
// cloud's frame to a robot base's (the simulator's table frame plays it), when known: the table's
// z is then within 90 degrees of the base's z and its x along the side nearest to the base's x.
// throws: nerp::Error "no table plane found: ..." (what names the view) when there is none.
PerceivedTable perceive_table(const graph::ObservedCloud& cloud,
                              const std::optional<Eigen::Matrix3d>& base_from_cloud,
                              const PerceptionParams& params, const std::string& what);
// With table_estimate.cover_objects: `table` grown under the objects resting on it
// (graph::cover_resting); segments: the view's segments, points in `table`'s frame. A camera
// whose image cuts the table sees objects, and their goals, beyond the plane's inliers.
// Returns whether the table's frame moved (the view's segments are then perceived again in it).
bool cover_resting_objects(PerceivedTable& table, const std::vector<graph::Segment>& segments,
                           const PerceptionParams& params);

}  // namespace nerp::plan
