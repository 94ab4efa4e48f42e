#pragma once
// Object alignment (paper IV-A): which current object is which target object.
//
// Cost = descriptor distance (graph/object_descriptor.h) between every current and every target
// segment; the Hungarian method picks the one-to-one pairing of least total cost. Segmentation
// can miss an object or merge two, so the counts may differ, and a pair whose descriptors are
// too different (cost > max_cost) is not taken to be the same object at all: both sides are
// then reported unmatched instead of being forced together.
#include <utility>
#include <vector>

#include "core/config.h"
#include "core/tensor.h"
#include "graph/object_descriptor.h"
#include "graph/segment.h"

namespace nerp::graph {

struct AlignmentParams {
  ObjectDescriptorParams descriptor;
  double max_cost = 0.5;  // pairs costing more are never matched; in [kMinMaxCost, 1], 1 = none
  static constexpr double kMinMaxCost = 1e-9;

  // Keys max_cost and the descriptor's fields (hue_bins, sat_bins, value_bins, weight_hue_sat,
  // weight_value, weight_shape) of a `features` section, in validate()'s ranges; absent keys
  // keep `defaults`. Read by planning (episode.perception.features) and training
  // (data.features) alike. Throws nerp::Error naming the file and key.
  static AlignmentParams from_config(const Config& features, const AlignmentParams& defaults);
  void validate() const;  // throws nerp::Error naming the field
};

struct Alignment {
  MatD cost;  // (N_t, N_T) descriptor distance, current segment x target segment
  std::vector<std::pair<int, int>> matches;  // (current, target) segment indices, by current
  std::vector<int> unmatched_current;        // ascending
  std::vector<int> unmatched_target;         // ascending

  bool complete() const { return unmatched_current.empty() && unmatched_target.empty(); }
};

// current: (N_t) descriptors, target: (N_T) descriptors, in segment order.
//   ensures: (N_t, N_T) cost; every segment appears exactly once among matches and unmatched;
//            matched pairs cost <= max_cost and, among the pairings that match the most
//            segments, have the least total cost. Empty sides are fine (all unmatched).
MatD descriptor_cost_matrix(const std::vector<ObjectDescriptor>& current,
                            const std::vector<ObjectDescriptor>& target,
                            const ObjectDescriptorParams& params = {});
Alignment align(const std::vector<ObjectDescriptor>& current,
                const std::vector<ObjectDescriptor>& target, const AlignmentParams& params = {});

// describe_object on every segment, then align.
//   requires: no empty segment (throws nerp::Error).
Alignment align_segments(const std::vector<Segment>& current, const std::vector<Segment>& target,
                         const AlignmentParams& params = {});

}  // namespace nerp::graph
