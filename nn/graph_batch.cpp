#include "nn/graph_batch.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <string>

#include "core/error.h"

namespace nerp::nn {
namespace {

// The structure of one complete graph of n nodes, in local numbering.
struct Single {
  ag::IndexLists node_neighbours;
  KSetLevel pairs, triples;
};

// All k-subsets of {0..n-1} in lexicographic order.
std::vector<std::vector<std::int32_t>> subsets(int n, int k) {
  std::vector<std::vector<std::int32_t>> out;
  if (k > n) return out;
  std::vector<std::int32_t> s(k);
  for (int i = 0; i < k; ++i) s[i] = i;
  for (;;) {
    out.push_back(s);
    int i = k - 1;
    while (i >= 0 && s[i] == n - k + i) --i;
    if (i < 0) break;
    ++s[i];
    for (int j = i + 1; j < k; ++j) s[j] = s[j - 1] + 1;
  }
  return out;
}

KSetLevel make_level(int n, int k) {
  KSetLevel level;
  const auto sets = subsets(n, k);
  std::map<std::vector<std::int32_t>, std::int32_t> id;
  for (std::size_t s = 0; s < sets.size(); ++s) id[sets[s]] = static_cast<std::int32_t>(s);
  std::vector<std::vector<std::int32_t>> of_node(n);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    level.members.add_list(sets[s]);
    for (auto v : sets[s]) of_node[v].push_back(static_cast<std::int32_t>(s));
    // Neighbours: replace one member by one non-member (local k-GNN neighbourhood; on a
    // complete graph every such swap is connected).
    std::vector<std::int32_t> nbrs;
    for (int out = 0; out < k; ++out) {
      for (int v = 0; v < n; ++v) {
        if (std::find(sets[s].begin(), sets[s].end(), v) != sets[s].end()) continue;
        auto t = sets[s];
        t[out] = v;
        std::sort(t.begin(), t.end());
        nbrs.push_back(id.at(t));
      }
    }
    std::sort(nbrs.begin(), nbrs.end());
    level.neighbours.add_list(nbrs);
  }
  for (auto& l : of_node) level.of_node.add_list(l);
  return level;
}

const Single& single(int n) {
  static std::mutex mu;
  static std::map<int, Single> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Single s;
  for (int i = 0; i < n; ++i) {
    std::vector<std::int32_t> nb;
    for (int j = 0; j < n; ++j)
      if (j != i) nb.push_back(j);
    s.node_neighbours.add_list(nb);
  }
  s.pairs = make_level(n, 2);
  s.triples = make_level(n, 3);
  return cache.emplace(n, std::move(s)).first->second;
}

void append_level(KSetLevel& dst, const KSetLevel& src, std::int32_t node_shift,
                  std::int32_t set_shift) {
  dst.members.append(src.members, node_shift);
  dst.neighbours.append(src.neighbours, set_shift);
  dst.of_node.append(src.of_node, set_shift);
}

}  // namespace

void GraphBatch::append(int n) {
  NERP_CHECK(n >= 1 && n <= kMaxObjects, "GraphBatch: a graph needs 1.." +
                                             std::to_string(kMaxObjects) + " objects, got " +
                                             std::to_string(n));
  const Single& s = single(n);
  const std::int32_t node_shift = num_nodes();
  const std::int32_t pair_shift = pairs.num_sets();
  const std::int32_t triple_shift = triples.num_sets();
  node_neighbours.append(s.node_neighbours, node_shift);
  append_level(pairs, s.pairs, node_shift, pair_shift);
  append_level(triples, s.triples, node_shift, triple_shift);
  node_offset.push_back(node_shift + n);
}

GraphBatch GraphBatch::build(const std::vector<int>& node_counts) {
  GraphBatch b;
  for (int n : node_counts) b.append(n);
  return b;
}

}  // namespace nerp::nn
