#include "graph/object_descriptor.h"

#include <gtest/gtest.h>

#include "graph/segment_oracle.h"
#include "graph_test_util.h"

namespace nerp::graph {
namespace {

using test::error_of;

// Oracle segments of five_objects() rendered twice: as given, and moved/turned/reordered.
struct TwoViews {
  std::vector<Segment> a, b;  // both in ascending instance id (oracle order): a[k] ~ b[k]
  TwoViews() {
    Rng rng = Rng(11).split("views");
    const auto solids = test::five_objects();
    a = segment_oracle(test::make_scene(solids, rng));
    b = segment_oracle(test::make_scene(test::permuted(solids, rng), rng));
  }
};

TEST(ObjectDescriptor, SameObjectIsCloserThanAnyOther) {
  const TwoViews v;
  ASSERT_EQ(v.a.size(), 5u);
  ASSERT_EQ(v.b.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const ObjectDescriptor di = describe_object(v.a[i]);
    const double same = descriptor_distance(di, describe_object(v.b[i]));
    EXPECT_LT(same, 0.1) << "object " << i + 1;
    for (std::size_t j = 0; j < 5; ++j) {
      if (j == i) continue;
      EXPECT_GT(descriptor_distance(di, describe_object(v.b[j])), same + 0.05)
          << "objects " << i + 1 << ", " << j + 1;
    }
  }
}

TEST(ObjectDescriptor, ShapeSeparatesObjectsOfOneColour) {
  const TwoViews v;
  // Objects 1 (box, 8 cm) and 5 (cylinder, 15 cm) are both red.
  const ObjectDescriptor box = describe_object(v.a[0]), cyl = describe_object(v.a[4]);
  EXPECT_NEAR(box.shape(0), 0.08f, 0.002f);
  EXPECT_NEAR(cyl.shape(0), 0.15f, 0.002f);
  EXPECT_NEAR(cyl.shape(1), 0.05f, 0.004f);
  EXPECT_NEAR(cyl.shape(2), 0.05f, 0.004f);

  ObjectDescriptorParams colour_only;
  colour_only.weight_shape = 0;
  EXPECT_LT(descriptor_distance(box, cyl, colour_only), 0.15);
  ObjectDescriptorParams shape_only;
  shape_only.weight_hue_sat = shape_only.weight_value = 0;
  EXPECT_GT(descriptor_distance(box, cyl, shape_only), 0.3);
}

TEST(ObjectDescriptor, DistanceIsASymmetricNormalisedScore) {
  const TwoViews v;
  for (const auto& x : v.a) {
    const ObjectDescriptor dx = describe_object(x);
    EXPECT_NEAR(dx.hue_sat.sum(), 1.0f, 1e-5f);
    EXPECT_NEAR(dx.value.sum(), 1.0f, 1e-5f);
    EXPECT_LT(descriptor_distance(dx, dx), 1e-6);
    for (const auto& y : v.b) {
      const ObjectDescriptor dy = describe_object(y);
      const double d = descriptor_distance(dx, dy);
      EXPECT_GE(d, 0);
      EXPECT_LE(d, 1);
      EXPECT_DOUBLE_EQ(d, descriptor_distance(dy, dx));
    }
  }
}

TEST(ObjectDescriptor, RejectsBadInput) {
  EXPECT_NE(error_of([] { describe_object(Segment{}); }).find("describe_object: segment"),
            std::string::npos);
  ObjectDescriptorParams p;
  p.hue_bins = 0;
  const TwoViews v;
  EXPECT_NE(error_of([&] { describe_object(v.a[0], p); }).find("hue_bins"), std::string::npos);
  ObjectDescriptorParams other;
  other.value_bins = 4;
  const ObjectDescriptor a = describe_object(v.a[0]), b = describe_object(v.a[0], other);
  EXPECT_NE(error_of([&] { descriptor_distance(a, b); }).find("same bins"), std::string::npos);
}

}  // namespace
}  // namespace nerp::graph
