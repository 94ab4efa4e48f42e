#pragma once
// The k-set structure of complete object graphs, and batches of graphs of different sizes.
//
// NeRP's scene graph is complete (every object pair is an edge, no self loops), so the whole
// 1-2-3-GNN structure depends only on the object count n:
//   level 1: nodes; neighbours of i = all j != i                     (n - 1 each)
//   level 2: unordered pairs; neighbours share exactly one object    (2 (n - 2) each)
//   level 3: unordered triples; neighbours share exactly two objects (3 (n - 3) each)
// (k (n - k) neighbours in general: swap one member for one non-member.) A batch concatenates
// graphs; every index list is shifted into the batch's row numbering, so one forward pass runs
// over all graphs with a handful of large GEMMs.
#include <cstdint>
#include <vector>

#include "autograd/index_lists.h"

namespace nerp::nn {

struct KSetLevel {
  ag::IndexLists members;     // set s -> its k member nodes (for mean-pooling level-1 outputs)
  ag::IndexLists neighbours;  // set s -> neighbouring sets (for max aggregation)
  ag::IndexLists of_node;     // node i -> the sets containing it (for the node readout)
  std::int32_t num_sets() const { return members.num_lists(); }
};

struct GraphBatch {
  std::vector<std::int32_t> node_offset{
      0};                          // graph g owns nodes [node_offset[g], node_offset[g+1])
  ag::IndexLists node_neighbours;  // level 1
  KSetLevel pairs;                 // level 2
  KSetLevel triples;               // level 3

  std::int32_t num_graphs() const { return static_cast<std::int32_t>(node_offset.size()) - 1; }
  std::int32_t num_nodes() const { return node_offset.back(); }
  std::int32_t graph_size(std::int32_t g) const { return node_offset[g + 1] - node_offset[g]; }

  // requires: every count in [1, kMaxObjects]. Throws nerp::Error naming the bad count.
  static GraphBatch build(const std::vector<int>& node_counts);
  // Appends one graph of n objects.
  void append(int n);

  static constexpr int kMaxObjects = 64;
};

}  // namespace nerp::nn
