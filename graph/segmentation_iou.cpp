#include "graph/segmentation_iou.h"

#include <map>
#include <string>

#include "core/error.h"

namespace nerp::graph {

std::vector<ObjectIou> segmentation_iou(const std::vector<std::int32_t>& ids,
                                        const std::vector<Segment>& segments) {
  std::map<std::int32_t, int> object_of_id;  // ascending ids -> dense object number
  for (std::int32_t id : ids)
    if (id > 0) object_of_id.emplace(id, 0);
  std::vector<ObjectIou> out;
  for (auto& [id, k] : object_of_id) {
    k = static_cast<int>(out.size());
    out.push_back(ObjectIou{id, 0, -1, 0});
  }
  std::vector<int> object(ids.size(), -1);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] <= 0) continue;
    object[i] = object_of_id[ids[i]];
    ++out[object[i]].num_points;
  }
  // overlap[s][o]: points of segment s that belong to object o.
  for (std::size_t s = 0; s < segments.size(); ++s) {
    std::vector<int> overlap(out.size(), 0);
    for (std::int32_t i : segments[s].indices) {
      NERP_CHECK(i >= 0 && static_cast<std::size_t>(i) < ids.size(),
                 "segmentation_iou: segments[" + std::to_string(s) + "]: index " +
                     std::to_string(i) + " is outside the " + std::to_string(ids.size()) + " ids");
      if (object[i] >= 0) ++overlap[object[i]];
    }
    const int seg_size = static_cast<int>(segments[s].indices.size());
    for (std::size_t o = 0; o < out.size(); ++o) {
      if (overlap[o] == 0) continue;
      const double iou = static_cast<double>(overlap[o]) /
                         static_cast<double>(out[o].num_points + seg_size - overlap[o]);
      if (iou > out[o].iou) {
        out[o].iou = iou;
        out[o].best_segment = static_cast<int>(s);
      }
    }
  }
  return out;
}

double mean_iou(const std::vector<ObjectIou>& ious) {
  if (ious.empty()) return 0;
  double sum = 0;
  for (const auto& x : ious) sum += x.iou;
  return sum / static_cast<double>(ious.size());
}

}  // namespace nerp::graph
