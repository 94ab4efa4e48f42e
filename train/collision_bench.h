#pragma once
// Inference speed of the collision net as the planner uses it: B x (N - 1) pairs per simulated
// rollout step, no gradients. Measures the input preparation (nn::collision_input: union,
// subsample, NormalizeScale) and the forward pass separately, for several num_points.
#include <cstdint>
#include <string>
#include <vector>

#include "nn/collision_net.h"

namespace nerp::train {

struct CollisionBenchOptions {
  int batch = 128;  // pairs per forward (32 proposals x 4 others)
  std::vector<int> num_points{128, 256};
  int cloud_points = 256;  // P: points per observed cloud (datasets' default)
  int threads = 2;         // 0 = all cores
  int reps = 20;           // timed forwards per num_points
  int warmup = 3;
  std::uint64_t seed = 0;
  nn::CollisionNetConfig model;  // the paper's net by default
};

struct CollisionBenchRow {
  int num_points = 0;
  double input_ms = 0;           // median per batch: building the inputs
  double forward_ms = 0;         // median per batch: the no-grad forward
  double pairs_per_s = 0;        // forward only
  double pairs_per_s_total = 0;  // inputs + forward
  bool graph_free = false;       // the no-grad forward recorded no graph
};

// Throws nerp::Error on bad options.
std::vector<CollisionBenchRow> bench_collision_forward(const CollisionBenchOptions& options);
std::string format_collision_bench(const CollisionBenchOptions& options,
                                   const std::vector<CollisionBenchRow>& rows);

}  // namespace nerp::train
