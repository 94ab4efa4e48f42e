#pragma once
// Storage placements (paper V-A: the expert and the classical baselines move an object that is
// in the way to a free spot): candidate spots sampled uniformly on the table top, tested in
// batched collision queries against one or more imagined scenes, a random survivor returned.
//
// Used by the classical heuristic (the occupant of a blocked target, kept clear of the blocked
// object at its target) and by the NeRP planner's storage fallback (a node whose every
// proposal was rejected, kept clear of the other nodes' targets).
#include <functional>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"
#include "plan/collision_checker.h"
#include "sim/table.h"

namespace nerp::plan {

struct StorageSearch {
  int candidates = 32;  // spots per batched query
  int rounds = 4;       // queries before the search gives up
};

// Displacement that takes a node out of every collision query: the checker culls pairs whose
// bounding boxes are apart, so a node this far away is never paired.
constexpr float kFarAway = 1.0e4f;

// (n, 3) offsets with every node but `keep` moved out of reach; `keep` at `keep_offset`: a
// scene in which only node `keep` (and the checker's obstacles) can be hit.
Mat only_node(const Mat& offsets, int keep, const Vec3& keep_offset);

// A storage translation for node j of an imagined scene (node k's cloud displaced by
// offsets(k) from the observation): j's centroid nodes(j, 0:3) + offsets(j) moves to a spot
// drawn uniformly on the table (same height), and the move is kept when j's footprint stays on
// the table, `reject` (if set) does not refuse it, and j collides with nothing in any of
// `scenes` (each an (n, 3) offsets matrix for the checker's queries).
//   requires: checker.set_scene() with the n observed node clouds; nodes (n, 6),
//             offsets (n, 3), 0 <= j < n, every scene (n, 3).
//   ensures:  δ (z = 0) of a random survivor; nullopt after `rounds` rounds with none.
//             Deterministic given rng's state.
std::optional<Vec3> find_storage(const Mat& nodes, const Mat& offsets, int j,
                                 const std::vector<const Mat*>& scenes,
                                 const CollisionChecker& checker, const sim::TableSpec& table,
                                 const StorageSearch& search, Rng& rng,
                                 CollisionStats* stats = nullptr,
                                 const std::function<bool(const Vec3&)>& reject = {});

}  // namespace nerp::plan
