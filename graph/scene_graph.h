#pragma once
// The scene graph's node features (paper IV-A): one node per matched object, V_i = [p_t, p_T],
// the centroids of that object's observed cloud now and in the target, in the table frame. The
// graph is complete, so its edges and k-set structure depend only on the node count and live in
// nn/graph_batch.h (GraphBatch::build({graph.num_nodes()})).
#include <vector>

#include "core/tensor.h"
#include "graph/alignment.h"
#include "graph/segment.h"

namespace nerp::graph {

struct SceneGraph {
  Mat nodes;                         // (n, 6) rows [p_t (3), p_T (3)], metres, table frame
  std::vector<int> current_segment;  // (n) node -> index into the current segments
  std::vector<int> target_segment;   // (n) node -> index into the target segments

  int num_nodes() const { return static_cast<int>(nodes.rows()); }
};

// Nodes in the order of alignment.matches (ascending current segment); unmatched segments get
// no node.
//   requires: every match's indices within the segment lists and those segments non-empty
//             (throws nerp::Error naming the match otherwise).
SceneGraph build_scene_graph(const std::vector<Segment>& current,
                             const std::vector<Segment>& target, const Alignment& alignment);

}  // namespace nerp::graph
