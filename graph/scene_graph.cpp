#include "graph/scene_graph.h"

#include <string>

#include "core/error.h"

namespace nerp::graph {

SceneGraph build_scene_graph(const std::vector<Segment>& current,
                             const std::vector<Segment>& target, const Alignment& alignment,
                             const NodePosition& position) {
  SceneGraph g;
  const auto n = static_cast<Index>(alignment.matches.size());
  g.nodes.resize(n, 6);
  for (Index k = 0; k < n; ++k) {
    const auto [i, j] = alignment.matches[static_cast<std::size_t>(k)];
    const std::string what = "build_scene_graph: alignment.matches[" + std::to_string(k) + "] (" +
                             std::to_string(i) + ", " + std::to_string(j) + ")";
    NERP_CHECK(i >= 0 && static_cast<std::size_t>(i) < current.size() && j >= 0 &&
                   static_cast<std::size_t>(j) < target.size(),
               what + ": expected indices below " + std::to_string(current.size()) + " and " +
                   std::to_string(target.size()) + " segments");
    NERP_CHECK(current[i].size() > 0 && target[j].size() > 0,
               what + ": expected non-empty segments");
    g.nodes.block<1, 3>(k, 0) = position.of(current[i]).transpose();
    g.nodes.block<1, 3>(k, 3) = position.of(target[j]).transpose();
    g.radius.push_back(current[i].footprint_radius());
    g.current_segment.push_back(i);
    g.target_segment.push_back(j);
  }
  return g;
}

}  // namespace nerp::graph
