#pragma once
// How well a segmentation recovers the true objects: per object, the IoU (over point indices)
// with its best-matching segment.
#include <cstdint>
#include <vector>

#include "graph/segment.h"

namespace nerp::graph {

struct ObjectIou {
  std::int32_t instance_id = 0;  // true object (renderer id > 0)
  int num_points = 0;            // points of that object in the cloud
  int best_segment = -1;         // index into the segments, -1 when no segment overlaps it
  double iou = 0;                // |object ∩ segment| / |object ∪ segment|, 0 without overlap
};

// ids: (N) the cloud's instance ids; ids <= 0 are not objects.
//   requires: every segment index in [0, N); throws nerp::Error otherwise.
//   ensures:  one entry per distinct id > 0, ascending ids. A merged segment scores low for
//             both objects it holds; a split object scores its larger part.
std::vector<ObjectIou> segmentation_iou(const std::vector<std::int32_t>& ids,
                                        const std::vector<Segment>& segments);

// Mean of the entries' iou; 0 for none.
double mean_iou(const std::vector<ObjectIou>& ious);

}  // namespace nerp::graph
