#pragma once
// Algorithm 1 lines 34-38: the placement points and cost map handed to a low-level controller.
// p_best is the centroid of the chosen placement; X_all the centroids of every collision-free
// placement of the executed step; X_B the k of them nearest to p_best within a ball; their cost
// the distance to p_best (the controller takes the cheapest one it can reach).
#include "core/tensor.h"

namespace nerp::plan {

struct PlacementMap {
  Mat points;   // (M, 3) X_B, ascending cost, table frame
  RowVec cost;  // (M) ||x - p_best||, metres
};

// requires: candidates (N, 3) (N may be 0), k >= 1, radius >= 0.
// ensures: M = min(k, #candidates within radius of p_best); ties keep the candidates' order.
PlacementMap placement_map(const Vec3& p_best, const Mat& candidates, int k, double radius);

}  // namespace nerp::plan
