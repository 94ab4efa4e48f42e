#pragma once
// The scene graph's node features (paper IV-A): one node per matched object, V_i = [p_t, p_T],
// the centroids of that object's observed cloud now and in the target, in the table frame. The
// graph is complete, so its edges and k-set structure depend only on the node count and live in
// nn/graph_batch.h (GraphBatch::build({graph.num_nodes()})).
#include <cmath>
#include <vector>

#include "core/tensor.h"
#include "graph/alignment.h"
#include "graph/segment.h"

namespace nerp::graph {

struct SceneGraph {
  Mat nodes;                         // (n, 6) rows [p_t (3), p_T (3)], metres, table frame
  std::vector<int> current_segment;  // (n) node -> index into the current segments
  std::vector<int> target_segment;   // (n) node -> index into the target segments
  // (n) each node's footprint radius in the current view (Segment::footprint_radius), metres:
  // what a core model with model.size_features reads beside V (docs/design.md §6.7).
  std::vector<float> radius;

  int num_nodes() const { return static_cast<int>(nodes.rows()); }
};

// Where a node's p_t / p_T sits on its segment: the centroid (the paper's ComputeMean), or
// Segment::top_centroid (xy from the top band; steadier under partial views).
struct NodePosition {
  enum class Kind { kCentroid, kTop } kind = Kind::kCentroid;
  double top_band = 0.01;  // metres (kTop)
  Vec3 of(const Segment& s) const {
    return kind == Kind::kTop ? s.top_centroid(top_band) : s.centroid();
  }
};

// How far node i's observed p_t is from its p_T in the table plane (metres), after moving it by
// `offset` (a planar move, (3) with z ignored). Every move the planners make is planar (they drop
// dz), so a height difference between the two views, e.g. a box segmented as top and side in one
// view and as top alone in the other, is no error a move could remove: counted in 3-D it kept
// a solved scene from ever passing the stop test (docs/design.md §5).
//   requires: i in [0, nodes.rows()), nodes (n, 6).
inline float planar_offset(const Mat& nodes, Index i, const Eigen::Ref<const RowVec>& offset) {
  const float dx = nodes(i, 0) + offset(0) - nodes(i, 3);
  const float dy = nodes(i, 1) + offset(1) - nodes(i, 4);
  return std::sqrt(dx * dx + dy * dy);
}
inline float planar_offset(const Mat& nodes, Index i) {
  const float dx = nodes(i, 0) - nodes(i, 3);
  const float dy = nodes(i, 1) - nodes(i, 4);
  return std::sqrt(dx * dx + dy * dy);
}

// Nodes in the order of alignment.matches (ascending current segment); unmatched segments get
// no node.
//   requires: every match's indices within the segment lists and those segments non-empty
//             (throws nerp::Error naming the match otherwise).
SceneGraph build_scene_graph(const std::vector<Segment>& current,
                             const std::vector<Segment>& target, const Alignment& alignment,
                             const NodePosition& position = {});

}  // namespace nerp::graph
