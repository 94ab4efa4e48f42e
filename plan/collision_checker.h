#pragma once
// Algorithm 1 lines 19-24: is a proposed placement free? A δ is rejected when the moved cloud's
// footprint leaves the table top, or when it collides with any other node's cloud. Pairs whose
// bounding boxes (grown by a margin) do not overlap cannot collide and never reach the network;
// the remaining (proposal, other) pairs of a whole query go through the collision model in one
// batched forward, and a pair collides when its probability exceeds ε.
//
// Clouds are displaced copies of the observed ones: node j of a rollout sits at
// clouds[j] + offsets(j) (its imagined moves so far), and the moved node at clouds[i] + shift.
// Obstacles are segmented objects without a node (not matched to the target view, e.g. hidden
// there): the planner cannot move them, but they still block placements.
#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"
#include "nn/collision_net.h"
#include "sim/table.h"

namespace nerp::plan {

struct CloudPair {
  Mat moved;  // (P0, 3) table frame: the object being placed
  Mat other;  // (P1, 3) table frame: an object that stays
};

// Anything that scores pairs of clouds for collision: the trained u_ξ, or a test double.
class PairCollisionModel {
 public:
  virtual ~PairCollisionModel() = default;
  // pairs (M) -> (M) collision probabilities in [0, 1]. Deterministic given rng's state.
  virtual std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng& rng) const = 0;
  // Points per input the model samples (clouds larger than this can be thinned before pairing
  // without changing what the model sees much); 0 = no limit.
  virtual int input_points() const { return 0; }
};

// u_ξ through nn::collision_input (union, mask column, subsample, NormalizeScale), no-grad.
class CollisionNetPairModel : public PairCollisionModel {
 public:
  // requires: net outlives this; num_points >= 1.
  CollisionNetPairModel(const nn::CollisionNet<float>& net, int num_points);
  std::vector<float> probabilities(const std::vector<CloudPair>& pairs, Rng& rng) const override;
  // A gap net (nn::CollisionNetConfig::gap_feature) measures gaps against clouds as dense as
  // its training clouds: nn::kGapCloudPoints.
  int input_points() const override;

 private:
  const nn::CollisionNet<float>& net_;
  int num_points_;
};

struct CollisionStats {
  std::int64_t queries = 0;    // placements checked
  std::int64_t pairs = 0;      // (placement, other node) pairs considered
  std::int64_t net_pairs = 0;  // of those, pairs the model scored (the rest were culled)
  double seconds = 0;          // in the model
};

class CollisionChecker {
 public:
  // model null: no collision test (collision: none), the table test still applies.
  // requires: threshold in [0, 1], margin >= 0.
  CollisionChecker(const PairCollisionModel* model, double threshold, double margin,
                   double table_margin);

  // The node clouds of one decision (observed, table frame), the obstacle clouds and the table
  // top. Clouds larger than the model's input are thinned to a random subset of that size
  // once, here.
  //   requires: every cloud (P_i >= 1, 3).
  void set_scene(const std::vector<Mat>& clouds, const sim::TableSpec& table, Rng& rng,
                 const std::vector<Mat>& obstacles = {});

  struct Query {
    int node = 0;                  // the node being placed
    Vec3 shift = Vec3::Zero();     // its cloud's displacement from the observation (offset + δ)
    const Mat* offsets = nullptr;  // (n, 3) displacements of every node in this rollout
  };

  // Whether node `node` displaced by `shift` keeps its footprint on the table top (shrunk by
  // table_margin). Exact on the observed points.
  bool on_table(int node, const Vec3& shift) const;
  // (Q) 1 = collides with some other node or an obstacle (the on-table test is the caller's).
  // One batched model call for all queries. Deterministic given rng's state.
  std::vector<std::uint8_t> collides(const std::vector<Query>& queries, Rng& rng,
                                     CollisionStats* stats = nullptr) const;

  int num_nodes() const { return num_nodes_; }

 private:
  const PairCollisionModel* model_;
  double threshold_, margin_, table_margin_;
  sim::TableSpec table_;
  int num_nodes_ = 0;
  std::vector<Mat> clouds_;    // (n + obstacles) thinned clouds (P_i', 3); nodes first
  std::vector<Vec3> lo_, hi_;  // (n + obstacles) bounds of the full observed clouds
};

}  // namespace nerp::plan
