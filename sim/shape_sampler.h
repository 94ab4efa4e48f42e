#pragma once
// Random shapes of the procedural families, and the split of families into those seen in
// training and those held out for unseen-object evaluation (paper V-A).
#include <string>
#include <vector>

#include "core/rng.h"
#include "sim/shape.h"

namespace nerp::sim {

// Which families a run may draw from. Five training families by default (DESIGN: "config lists
// which"); the held-out ones are the rest.
struct FamilySplit {
  std::vector<ShapeFamily> train = {ShapeFamily::kBox, ShapeFamily::kCylinder,
                                    ShapeFamily::kEllipsoid, ShapeFamily::kBowl, ShapeFamily::kMug};
  std::vector<ShapeFamily> held_out = {ShapeFamily::kCone, ShapeFamily::kBottle,
                                       ShapeFamily::kIrregular};

  // From lists of family names (as in configs/datagen.yaml). Throws nerp::Error naming `key`
  // when a name is unknown, a list is empty, or a family is in both lists.
  static FamilySplit from_names(const std::vector<std::string>& train,
                                const std::vector<std::string>& held_out,
                                const std::string& key = "objects");
};

struct ShapeSamplerParams {
  // Multiplies every length of the built-in ranges (objects of ~4-16 cm at 1).
  double scale = 1.0;
};

// A random shape of `family` with random proportions and colour. Deterministic given rng's state.
Shape sample_shape(ShapeFamily family, Rng& rng, const ShapeSamplerParams& params = {});
// A random family from `families` (uniform), then a random shape of it.
Shape sample_shape(const std::vector<ShapeFamily>& families, Rng& rng,
                   const ShapeSamplerParams& params = {});

}  // namespace nerp::sim
