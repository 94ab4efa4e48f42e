#pragma once
// Random rearrangement problems (paper IV-D): N objects placed collision-free at random (x, y,
// yaw) on a table of random size; the target gives every object the place of another one (a
// derangement), so each goal is occupied at the start, or sorts them by family (TargetLayout).
// A problem whose target arrangement cannot be made collision-free within the attempt limits is
// reported as a failure, never a hang.
#include <limits>
#include <optional>
#include <string>

#include "core/config.h"
#include "core/rng.h"
#include "sim/scene.h"
#include "sim/shape_sampler.h"

namespace nerp::sim {

class World;

struct Range {
  double lo, hi;
};

// `key: [lo, hi]` of section c (absent: def), both within [lo_min, hi_max] and lo <= hi.
// Throws nerp::Error "<file>: <section>.<key>: ..." otherwise.
Range read_range(const Config& c, const std::string& key, Range def, double lo_min,
                 double hi_max = std::numeric_limits<double>::infinity());

// How the target arrangement is made (scene.target_layout).
//  kDerangement: every object takes another's initial spot (paper IV-D; each goal is occupied
//    at the start).
//  kSort: the paper's real-robot sorting task (V-C): the table is cut along x into one strip
//    per family, in the order of `families`, and each object's target is a random spot in its
//    family's strip, min_gap from the other targets and kSortMinMove from its initial spot.
//    Object k is of family families[k mod F], so every family is present.
enum class TargetLayout { kDerangement, kSort };
constexpr double kSortMinMove = 0.02;  // metres: no object of a sorting problem starts at its goal

struct SceneSamplerParams {
  int num_objects = 5;  // 2..8
  Range table_size_x{0.6, 0.9};
  Range table_size_y{0.45, 0.7};
  double table_thickness = 0.04;
  std::vector<ShapeFamily> families = FamilySplit{}.train;
  ShapeSamplerParams shapes;
  double min_gap = 0.01;           // clearance between objects, in both arrangements (metres)
  double edge_margin = 0.01;       // clearance from the table edge (metres)
  bool random_target_yaw = false;  // false: objects keep their yaw (moves are translations)
  int placement_attempts = 200;    // random poses tried per object
  int layout_attempts = 20;        // initial layouts tried per problem
  int target_attempts = 50;        // derangements (sorted arrangements) tried per layout
  TargetLayout target_layout = TargetLayout::kDerangement;

  // Throws nerp::Error naming the field and value: num_objects outside 2..8, bad ranges,
  // non-positive attempt limits, more objects than can fit on the largest table, or a sort
  // with fewer than two families or fewer objects than families.
  void validate() const;
};

struct SamplerStats {
  int problems = 0;        // sample() calls
  int failures = 0;        // of those, problems that could not be made
  int layout_retries = 0;  // initial layouts abandoned
  int target_retries = 0;  // target arrangements rejected (collision or off the table)
};

class SceneSampler {
 public:
  explicit SceneSampler(const SceneSamplerParams& params);  // validates

  // One problem drawn from rng (its state advances), or nullopt when it could not be made
  // (counted in stats().failures). Same rng state, same problem.
  std::optional<SceneSpec> sample(Rng& rng);

  const SamplerStats& stats() const { return stats_; }
  const SceneSamplerParams& params() const { return params_; }

 private:
  // kSort: scene.target for scene.initial, objects 1..n of w (posed anew); false when an
  // object found no spot in placement_attempts draws.
  bool sort_targets(SceneSpec& scene, World& w, Rng& rng) const;

  SceneSamplerParams params_;
  SamplerStats stats_;
};

// A uniformly random permutation of 0..n-1 without fixed points (n >= 2).
std::vector<int> random_derangement(int n, Rng& rng);

}  // namespace nerp::sim
