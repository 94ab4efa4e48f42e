#pragma once
// Training pairs of the collision net u_ξ (docs/design.md §6.6) from a nerp dataset: two *observed*
// object clouds of one view (partial, oracle-segmented), the first ("moved") translated by t,
// labelled by the true shapes: World::collides of the moved object at its pose + t against the
// other. The true signed distance d rides along for metrics.
//
// Where the pairs lie: most near contact, where the planner's decisions are hard. For a pair
// (a, b), a direction u on the table is drawn and a's base is put at b's base + s u. The contact
// offset s_c (signed distance 0) is found from outside by stepping in and bisecting, then
//   near: s = s_c + x, x ~ Laplace(0, near_scale) (half colliding, half free; |d| <= |x|),
//   far:  d ~ U(far_min, far_max) by bisection on the free side (free),
//   deep: s = s_c - U(deep_min, deep_max), clipped at b's base (overlapping: colliding unless a
//         nests in b; thin-walled shapes only ever penetrate as deep as their walls).
// Everything is deterministic given the seed: problem i draws from Rng(seed).split("pairs")
// .split(problem generator index), whatever the thread count.
#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/tensor.h"
#include "sim/dataset_problem.h"

namespace nerp::train {

// Config section `pairs` (configs/train/collision.yaml).
struct PairSamplingParams {
  int pairs_per_problem = 20;
  int views_per_problem = 3;   // distinct views a problem's pairs come from (bounds memory)
  int pairs_per_contact = 2;   // poses drawn along one approach ray (its contact search is
                               // the costly part of a pair)
  double near_fraction = 0.7;  // the rest is split into far and deep
  double far_fraction = 0.15;  // deep = 1 - near - far
  double near_scale = 0.01;    // metres: Laplace scale of the near offsets from contact
  double near_max = 0.05;      // metres: near offsets are clipped to [-near_max, near_max]
  double far_min = 0.02, far_max = 0.10;    // metres: signed distance of the far pairs
  double deep_min = 0.02, deep_max = 0.06;  // metres: offset of the deep pairs past contact
  double z_jitter = 0.0;    // metres: upward offset of the moved object drawn in [0, z_jitter]
  double tolerance = 1e-4;  // metres: far pairs' distances are within this of their targets

  // Throws nerp::Error naming the field when a value is out of range or inconsistent.
  void validate() const;
};

enum class PairKind : std::uint8_t { kNear = 0, kFar = 1, kDeep = 2 };

struct CollisionPair {
  std::int32_t moved = 0, other = 0;                      // clouds: indices into PairSet::refs
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();  // added to the moved cloud (m)
  // True signed distance at the translated pose (m): > 0 gap, < 0 minus the penetration depth.
  // Exact (World::distance) up to kPairDistanceCap, a lower bound beyond; far pairs: within
  // PairSamplingParams::tolerance (the bisection's bracket: the signed distance is 1-Lipschitz
  // in the translation).
  float distance = 0;
  bool collides = false;  // World::collides at the translated pose
  PairKind kind = PairKind::kNear;
};

// Distances are computed exactly up to this (m): enough for the metrics' >= 2 cm bin, and it
// lets World::distance skip the part pairs that are farther apart.
inline constexpr double kPairDistanceCap = 0.03;

// Which stored cloud: dataset row (DatasetReader index), observation, instance id.
struct CloudRef {
  std::int64_t problem = 0;
  std::int32_t observation = 0;
  std::int32_t instance = 0;
};

struct PairSet {
  int points = 0;              // P: points per cloud
  std::vector<CloudRef> refs;  // (C)
  std::vector<float> xyz;      // (C, P, 3) row-major, table frame (grows without copies)
  std::vector<CollisionPair> pairs;

  std::size_t size() const { return pairs.size(); }
  std::size_t num_clouds() const { return refs.size(); }
  // Cloud c: (P, 3)
  Eigen::Map<const MatT<float>> cloud(std::int32_t c) const {
    return Eigen::Map<const MatT<float>>(xyz.data() + static_cast<std::size_t>(c) * points * 3,
                                         points, 3);
  }
  // Appends cloud (P, 3) with its reference; returns its index.
  std::int32_t add_cloud(const CloudRef& ref, const Eigen::Ref<const MatT<float>>& cloud);
  // The pair's moved cloud at its translated pose: (P, 3).
  MatT<float> moved_cloud(const CollisionPair& p) const;
  // Appends another set's clouds and pairs (indices shifted). requires: same P or one empty.
  void append(const PairSet& part);
};

struct PairStats {
  std::int64_t problems = 0;            // problems read
  std::int64_t views = 0;               // views pairs were drawn from
  std::int64_t pairs = 0;               // pairs made
  std::int64_t colliding = 0;           // of them labelled colliding
  std::int64_t unreachable = 0;         // draws given up: no pose along 3 directions had the target
  std::int64_t distance_queries = 0;    // World queries (distance or collides) made
  std::int64_t by_kind[3] = {0, 0, 0};  // near, far, deep

  void add(const PairStats& o);
};

// The pairs of one problem (refs use `problem_row`, the DatasetReader index). Views with fewer
// than two seen objects are not used; a problem without such a view gives no pairs.
//   requires: params.validate() passes.
PairSet make_problem_pairs(const sim::Problem& problem, std::int64_t problem_row,
                           const PairSamplingParams& params, std::uint64_t seed, PairStats& stats);

// The true poses of every object in observation `obs` of `problem`: initial, target, or the
// initial poses with expert steps 0..step applied. Throws nerp::Error on a bad index.
std::vector<sim::PlanarPose> observation_poses(const sim::Problem& problem, std::size_t obs);

struct CollisionData {
  PairSet train, val;
  PairStats stats;
  std::string dataset_dir;
  std::string dataset_fingerprint;  // SHA-256 of the dataset's manifest.json
  // The sampling parameters and seed the pairs were made with, as describe() writes them
  // (a resumed run checks its config against them).
  std::map<std::string, std::string> params;
  bool interrupted = false;  // Ctrl-C during generation: the sets are incomplete
};

// "pairs.<field>" -> exact text for every sampling parameter, plus "pairs.seed" and
// "pairs.val_fraction".
std::map<std::string, std::string> describe(const PairSamplingParams& params, std::uint64_t seed,
                                            double val_fraction);

// Pairs of every problem of the dataset in `dir`, split by problem: a `val_fraction` of the
// problems, chosen by Rng(seed).split("split") as for the core samples, give the validation
// pairs. Problems are read on this thread (HDF5 is not thread-safe) and their pairs made on
// `threads` threads (0 = all cores), each with its own Bullet worlds. Progress bar on stderr.
//   throws: nerp::Error from the reader (naming the file) or when no training pair is made.
CollisionData generate_collision_pairs(const std::string& dir, const PairSamplingParams& params,
                                       double val_fraction, std::uint64_t seed, int threads,
                                       bool show_progress = true);
// The same split of dataset rows as generate_collision_pairs: true for validation rows.
std::vector<bool> validation_rows(std::int64_t rows, double val_fraction, std::uint64_t seed);

}  // namespace nerp::train
