#pragma once
// Procedural "unknown objects" (paper IV-D): a family, its parameters, a colour, a rendering mesh
// and the convex parts Bullet collides with. Every shape's frame has z up, the base on z = 0 and
// the footprint centred on the origin, so an upright object rests on the table at z = 0.
#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

#include "sim/convex_part.h"
#include "sim/triangle_mesh.h"

namespace nerp::sim {

enum class ShapeFamily { kBox, kCylinder, kEllipsoid, kCone, kBowl, kMug, kBottle, kIrregular };

inline constexpr ShapeFamily kAllFamilies[] = {
    ShapeFamily::kBox,  ShapeFamily::kCylinder, ShapeFamily::kEllipsoid, ShapeFamily::kCone,
    ShapeFamily::kBowl, ShapeFamily::kMug,      ShapeFamily::kBottle,    ShapeFamily::kIrregular};

std::string_view family_name(ShapeFamily f);
// Throws nerp::Error naming `name` and listing the valid names.
ShapeFamily family_from_name(std::string_view name);

// Names of the fixed parameters of a family, in the order make_shape expects them (metres).
// kIrregular has these plus 2K polygon coordinates (x0, y0, x1, y1, ...) after them.
const std::vector<std::string>& param_names(ShapeFamily f);

struct Shape {
  ShapeFamily family = ShapeFamily::kBox;
  std::vector<double> params;               // as param_names(family); stored in datasets
  Eigen::Vector3f color{0.5f, 0.5f, 0.5f};  // linear RGB in [0, 1]
  TriangleMesh mesh;                        // rendering mesh, object frame
  std::vector<ConvexPart> parts;            // collision and ray-cast geometry, object frame
  // Footprint radius: max distance of the geometry from the z axis (for sampling layouts).
  double radius = 0;
  double height = 0;
};

// Builds a shape from its parameters. Throws nerp::Error naming the parameter and value when a
// parameter is not positive or the proportions are impossible (e.g. a mug wall thicker than its
// radius).
Shape make_shape(ShapeFamily family, const std::vector<double>& params,
                 const Eigen::Vector3f& color = Eigen::Vector3f(0.5f, 0.5f, 0.5f));

}  // namespace nerp::sim
