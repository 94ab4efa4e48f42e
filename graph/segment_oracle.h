#pragma once
// `oracle` segmentation: the renderer's instance mask, one segment per object id.
#include <vector>

#include "graph/observed_cloud.h"
#include "graph/segment.h"

namespace nerp::graph {

// Groups the points by instance id; ids <= 0 (0 = table/background, -1 = no object) are
// dropped, and so are objects with fewer than min_points visible points.
//   requires: cloud valid with ids (validate(cloud, ..., true)); min_points >= 1.
//   ensures:  segments in ascending id order, each with instance_id set and size() >= min_points;
//             segment_iou() of the result against cloud.ids is 1 for every kept object.
std::vector<Segment> segment_oracle(const ObservedCloud& cloud, int min_points = 1);

}  // namespace nerp::graph
