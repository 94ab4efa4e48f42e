// The k-set structure of complete graphs and batching.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "nn/graph_batch.h"

namespace nerp {
namespace {

std::int64_t choose(int n, int k) {
  if (k > n) return 0;
  std::int64_t r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

TEST(GraphBatch, CountsAndDegreesMatchTheDefinition) {
  for (int n = 1; n <= 9; ++n) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const auto b = nn::GraphBatch::build({n});
    EXPECT_EQ(b.num_nodes(), n);
    EXPECT_EQ(b.pairs.num_sets(), choose(n, 2));
    EXPECT_EQ(b.triples.num_sets(), choose(n, 3));
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(b.node_neighbours.size(i), n - 1);
      EXPECT_EQ(b.pairs.of_node.size(i), choose(n - 1, 1));
      EXPECT_EQ(b.triples.of_node.size(i), choose(n - 1, 2));
    }
    for (int s = 0; s < b.pairs.num_sets(); ++s) EXPECT_EQ(b.pairs.neighbours.size(s), 2 * (n - 2));
    for (int s = 0; s < b.triples.num_sets(); ++s)
      EXPECT_EQ(b.triples.neighbours.size(s), 3 * (n - 3));
  }
}

TEST(GraphBatch, NeighbouringSetsShareAllButOneMember) {
  const auto b = nn::GraphBatch::build({6});
  const auto& l = b.triples;
  auto members = [&](int s) {
    return std::set<int>(l.members.items.begin() + l.members.offsets[s],
                         l.members.items.begin() + l.members.offsets[s + 1]);
  };
  for (int s = 0; s < l.num_sets(); ++s) {
    for (int k = l.neighbours.offsets[s]; k < l.neighbours.offsets[s + 1]; ++k) {
      const int t = l.neighbours.items[k];
      std::vector<int> common;
      auto a = members(s), c = members(t);
      std::set_intersection(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(common));
      EXPECT_EQ(common.size(), 2u) << "sets " << s << " and " << t;
    }
  }
}

TEST(GraphBatch, BatchingShiftsIndicesIntoEachGraph) {
  const auto b = nn::GraphBatch::build({3, 1, 4});
  EXPECT_EQ(b.num_graphs(), 3);
  EXPECT_EQ(b.node_offset, (std::vector<std::int32_t>{0, 3, 4, 8}));
  EXPECT_EQ(b.pairs.num_sets(), 3 + 0 + 6);
  EXPECT_EQ(b.triples.num_sets(), 1 + 0 + 4);
  // The lone node of graph 1 has no neighbours and belongs to no set.
  EXPECT_EQ(b.node_neighbours.size(3), 0);
  EXPECT_EQ(b.pairs.of_node.size(3), 0);
  // Every pair's members belong to one graph.
  for (int s = 0; s < b.pairs.num_sets(); ++s) {
    const int u = b.pairs.members.items[2 * s], v = b.pairs.members.items[2 * s + 1];
    auto graph = [&](int node) {
      return std::upper_bound(b.node_offset.begin(), b.node_offset.end(), node) -
             b.node_offset.begin();
    };
    EXPECT_EQ(graph(u), graph(v));
  }
  b.pairs.neighbours.check(b.pairs.num_sets(), "pairs");
  b.triples.members.check(b.num_nodes(), "triples");
}

TEST(GraphBatch, RejectsBadObjectCounts) {
  EXPECT_THROW(nn::GraphBatch::build({3, 0}), Error);
  EXPECT_THROW(nn::GraphBatch::build({nn::GraphBatch::kMaxObjects + 1}), Error);
}

}  // namespace
}  // namespace nerp
