#include "train/collate.h"

#include "core/error.h"

namespace nerp::train {

CoreBatch collate(const std::vector<const CoreSample*>& samples) {
  NERP_CHECK(!samples.empty(), "collate: no samples");
  CoreBatch b;
  Index rows = 0;
  for (const CoreSample* s : samples) {
    NERP_CHECK_SHAPE(s->nodes.cols() == 6 && s->nodes.rows() >= 1,
                     "collate: sample of problem " + std::to_string(s->problem) + " has nodes " +
                         shape_str(s->nodes) + ", expected (n >= 1, 6)");
    NERP_CHECK(s->selected >= 0 && s->selected < s->nodes.rows(),
               "collate: sample of problem " + std::to_string(s->problem) + " selects node " +
                   std::to_string(s->selected) + " of " + std::to_string(s->nodes.rows()));
    b.graphs.append(static_cast<int>(s->nodes.rows()));
    rows += s->nodes.rows();
  }
  const Index g = static_cast<Index>(samples.size());
  b.x.resize(rows, 6);
  b.targets.delta.resize(g, 3);
  b.targets.goal.resize(g, 1);
  for (Index i = 0; i < g; ++i) {
    const CoreSample& s = *samples[i];
    b.x.middleRows(b.graphs.node_offset[i], s.nodes.rows()) = s.nodes;
    b.targets.selected.push_back(s.selected);
    b.targets.delta.row(i) = s.delta.transpose();
    b.targets.goal(i, 0) = s.goal;
  }
  return b;
}

}  // namespace nerp::train
