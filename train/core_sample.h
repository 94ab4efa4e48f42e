#pragma once
// One supervised example for the NeRP core nets: the scene graph of one expert step.
#include <cstdint>
#include <vector>

#include "core/tensor.h"

namespace nerp::train {

struct CoreSample {
  Mat nodes;                  // (n, 6) V_i = [p_t, p_T], table frame, metres
  std::int32_t selected = 0;  // node the expert moved
  Vec3 delta = Vec3::Zero();  // the expert's translation δ̄ of that object
  float goal = 0;             // y_r: 1 for a goal move, 0 for a storage move
  std::int64_t problem = 0;   // source problem (validation is split by problem, not by step)
  std::int32_t step = 0;      // the expert step this sample is
  std::vector<std::int32_t> objects;  // (n) scene object of each node's current segment
  std::vector<float> radius;          // (n) footprint radius of each node's object, metres
  // (n) each node's footprint radius as its current segment shows it (graph::Segment::
  // footprint_radius), metres: the column a model with model.size_features reads, computed as
  // the planner's perception computes it (radius above is the shape's, for storage targets).
  std::vector<float> observed_radius;
  Eigen::Vector2f table_half = Eigen::Vector2f::Zero();  // the table's half extents (x, y)
};

}  // namespace nerp::train
