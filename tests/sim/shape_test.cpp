#include "sim/shape.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/shape_sampler.h"

namespace nerp::sim {
namespace {

// Signed volume of a closed mesh (divergence theorem); positive iff faces point outward.
double mesh_volume(const TriangleMesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).cast<double>();
    const Eigen::Vector3d b = m.vertices.row(m.faces(f, 1)).cast<double>();
    const Eigen::Vector3d c = m.vertices.row(m.faces(f, 2)).cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

TEST(Shape, EveryFamilySamplesValidGeometry) {
  Rng rng(7);
  for (ShapeFamily f : kAllFamilies) {
    for (int i = 0; i < 20; ++i) {
      const Shape s = sample_shape(f, rng);
      SCOPED_TRACE(std::string(family_name(f)));
      EXPECT_FALSE(s.parts.empty());
      EXPECT_GT(s.mesh.faces.rows(), 0);
      EXPECT_GT(mesh_volume(s.mesh), 0) << "mesh faces must point outward";
      EXPECT_NEAR(s.mesh.vertices.col(2).minCoeff(), 0.0, 1e-6) << "base must be on z = 0";
      EXPECT_GT(s.radius, 0.01);
      EXPECT_LT(s.radius, 0.15);
      for (const ConvexPart& p : s.parts)
        if (p.kind == PartKind::kHull) {
          EXPECT_GE(p.planes.rows(), 4);
        }
    }
  }
}

TEST(Shape, ConcaveFamiliesAreCompounds) {
  Rng rng(1);
  EXPECT_GT(sample_shape(ShapeFamily::kBowl, rng).parts.size(), 10u);
  EXPECT_GT(sample_shape(ShapeFamily::kMug, rng).parts.size(), 10u);
  EXPECT_EQ(sample_shape(ShapeFamily::kBottle, rng).parts.size(), 3u);
}

TEST(Shape, SameSeedSameShape) {
  Rng a(42), b(42);
  for (ShapeFamily f : kAllFamilies) {
    const Shape s = sample_shape(f, a), t = sample_shape(f, b);
    EXPECT_EQ(s.params, t.params);
    EXPECT_EQ(s.color, t.color);
    EXPECT_EQ(s.mesh.vertices, t.mesh.vertices);
  }
}

TEST(Shape, NegativeSizeNamesParameterAndValue) {
  try {
    make_shape(ShapeFamily::kCylinder, {-0.02, 0.1});
    FAIL() << "expected nerp::Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "make_shape(cylinder): radius = -0.02 must be positive");
  }
  EXPECT_THROW(make_shape(ShapeFamily::kBox, {0.1, 0.1}), Error);
  EXPECT_THROW(make_shape(ShapeFamily::kMug, {0.03, 0.08, 0.04, 0.02, 0.01}), Error);
  // A clockwise polygon is rejected.
  EXPECT_THROW(make_shape(ShapeFamily::kIrregular, {0.05, 1, 0, 0, 0, 0.05, 0.05, 0}), Error);
}

TEST(Shape, FamilyNamesRoundTripAndSplitValidates) {
  for (ShapeFamily f : kAllFamilies) EXPECT_EQ(family_from_name(family_name(f)), f);
  EXPECT_THROW(family_from_name("teapot"), Error);
  const FamilySplit s = FamilySplit::from_names({"box", "mug"}, {"cone"});
  EXPECT_EQ(s.train.size(), 2u);
  EXPECT_THROW(FamilySplit::from_names({"box"}, {"box"}), Error);
  const FamilySplit d;
  EXPECT_EQ(d.train.size(), 5u);
  EXPECT_EQ(d.train.size() + d.held_out.size(), std::size(kAllFamilies));
}

}  // namespace
}  // namespace nerp::sim
