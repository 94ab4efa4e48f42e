// Samples from a hand-made 3-object problem: nodes from observed clouds, labels from the expert.
#include <gtest/gtest.h>

#include "core/error.h"
#include "train/dataset_samples.h"

namespace nerp {
namespace {

// A view in which object k (instance id k + 1) is a small cloud of 4 points around centre[k];
// objects listed in `hidden` are not seen.
sim::Observation view(const std::vector<Vec3>& centre, const std::vector<int>& hidden = {}) {
  sim::Observation o;
  std::vector<int> ids;
  for (int k = 0; k < static_cast<int>(centre.size()); ++k)
    if (std::find(hidden.begin(), hidden.end(), k) == hidden.end()) ids.push_back(k);
  o.xyz.resize(static_cast<Index>(ids.size()) * 4, 3);
  o.rgb.resize(o.xyz.rows(), 3);
  o.rgb.setZero();
  for (std::size_t j = 0; j < ids.size(); ++j) {
    o.instance_ids.push_back(ids[j] + 1);
    o.visible_points.push_back(4);
    for (int p = 0; p < 4; ++p) {
      // Offsets cancel in the mean, so the centroid is exactly centre[k].
      const float s = (p % 2 ? 0.01f : -0.01f) * (p < 2 ? 1.0f : 2.0f);
      o.xyz.row(static_cast<Index>(j * 4 + p)) =
          centre[ids[j]].transpose() + Vec3(s, -s, 0).transpose();
    }
  }
  return o;
}

sim::ExpertStep step(int object, Vec3 t, bool goal) {
  sim::ExpertStep s;
  s.object = object;
  s.translation = t.cast<double>();
  s.to_goal = goal;
  return s;
}

TEST(DatasetSamples, HandMadeThreeObjectSwap) {
  // Objects 0 and 1 swap places; object 2 is already at its goal.
  const Vec3 a(0.1f, 0, 0.02f), b(-0.1f, 0, 0.02f), c(0, 0.2f, 0.03f), storage(0, -0.2f, 0.02f);
  sim::Problem p;
  p.index = 42;
  p.success = true;
  p.steps = {step(0, storage - a, false), step(1, a - b, true), step(0, b - storage, true)};
  p.observations = {view({a, b, c}), view({b, a, c}), view({storage, b, c}), view({storage, a, c}),
                    view({b, a, c})};
  std::vector<train::CoreSample> out;
  train::SampleStats stats;
  train::append_samples(p, out, stats);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(stats.samples, 3);
  // Step 0: object 0 from a to storage, nodes [p_t, p_T] in instance order.
  EXPECT_EQ(out[0].selected, 0);
  EXPECT_EQ(out[0].goal, 0.0f);
  EXPECT_TRUE(
      out[0].nodes.row(0).isApprox((RowVec(6) << a.transpose(), b.transpose()).finished(), 1e-6f));
  EXPECT_TRUE(
      out[0].nodes.row(2).isApprox((RowVec(6) << c.transpose(), c.transpose()).finished(), 1e-6f));
  EXPECT_TRUE(out[0].delta.isApprox(storage - a));
  // Step 1 sees the scene after step 0: object 0 in storage.
  EXPECT_EQ(out[1].selected, 1);
  EXPECT_EQ(out[1].goal, 1.0f);
  EXPECT_TRUE((out[1].nodes.block<1, 3>(0, 0).isApprox(storage.transpose(), 1e-6f)));
  EXPECT_EQ(out[2].problem, 42);
  // Each node's footprint as its current cloud shows it: the 4 points lie on a diagonal
  // 2 cm either way of the centre in x and y, so the circle about their box's centre is
  // 2√2 cm.
  for (const auto& s : out) {
    ASSERT_EQ(s.observed_radius.size(), 3u);
    for (const float r : s.observed_radius) EXPECT_NEAR(r, 0.02f * std::sqrt(2.0f), 1e-6f);
  }
}

TEST(DatasetSamples, SkipsUnseenMovedObjectsAndFailedProblems) {
  const Vec3 a(0.1f, 0, 0), b(-0.1f, 0, 0);
  sim::Problem p;
  p.success = true;
  p.steps = {step(1, a - b, true)};
  p.observations = {view({a, b}, {1}), view({b, a}), view({a, a})};
  std::vector<train::CoreSample> out;
  train::SampleStats stats;
  train::append_samples(p, out, stats);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(stats.unseen_moved, 1);
  p.success = false;
  train::append_samples(p, out, stats);
  EXPECT_EQ(stats.failed_problems, 1);
  p.success = true;
  p.observations.pop_back();
  p.observations.pop_back();
  EXPECT_THROW(train::append_samples(p, out, stats), Error);
}

}  // namespace
}  // namespace nerp
