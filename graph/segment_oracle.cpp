#include "graph/segment_oracle.h"

#include <map>
#include <string>

#include "core/error.h"

namespace nerp::graph {

std::vector<Segment> segment_oracle(const ObservedCloud& cloud, int min_points) {
  validate(cloud, "segment_oracle: cloud", /*require_ids=*/true);
  NERP_CHECK(min_points >= 1,
             "segment_oracle: min_points: expected >= 1, got " + std::to_string(min_points));
  std::map<std::int32_t, std::vector<std::int32_t>> by_id;  // ordered: ascending ids
  for (Index i = 0; i < cloud.size(); ++i)
    if (cloud.ids[i] > 0) by_id[cloud.ids[i]].push_back(static_cast<std::int32_t>(i));
  std::vector<Segment> out;
  for (auto& [id, indices] : by_id)
    if (static_cast<int>(indices.size()) >= min_points)
      out.push_back(make_segment(cloud, std::move(indices), id));
  return out;
}

}  // namespace nerp::graph
