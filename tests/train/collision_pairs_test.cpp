// Collision pairs from hand-made problems: labels are the true shapes' collision test, the
// distances are the analytic ones of two boxes, the classes are balanced and the distances
// concentrated near contact, and the sampling is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/world.h"
#include "train/collision_batch.h"
#include "train/collision_pairs.h"

namespace nerp {
namespace {

constexpr float kHalf = 0.05f;   // boxes of 10 x 10 cm footprint
constexpr float kHeight = 0.2f;  // tall: the penetration depth is always horizontal
constexpr int kPoints = 16;      // points per cloud

// A view's cloud of object k: kPoints points on its box's sides around `centre`.
MatT<float> box_cloud(const sim::PlanarPose& pose) {
  MatT<float> c(kPoints, 3);
  for (int i = 0; i < kPoints; ++i) {
    const float a = 2 * 3.14159265f * static_cast<float>(i) / kPoints;
    c.row(i) << static_cast<float>(pose.x) + kHalf * std::cos(a),
        static_cast<float>(pose.y) + kHalf * std::sin(a), kHeight * (i % 4) / 4.0f;
  }
  return c;
}

// Two (or three) upright boxes, seen in the initial view, with no expert steps.
sim::Problem box_problem(int objects = 2) {
  sim::Problem p;
  p.index = 7;
  p.success = true;
  p.scene.table = {0.9, 0.7, 0.04};
  for (int k = 0; k < objects; ++k) {
    p.scene.shapes.push_back(
        sim::make_shape(sim::ShapeFamily::kBox, {2 * kHalf, 2 * kHalf, kHeight}));
    p.scene.initial.push_back({-0.2 + 0.2 * k, 0.05 * k, 0});
  }
  p.scene.target = p.scene.initial;
  sim::Observation o;
  o.kind = sim::Observation::Kind::kInitial;
  o.xyz.resize(objects * kPoints, 3);
  for (int k = 0; k < objects; ++k) {
    o.instance_ids.push_back(k + 1);
    o.visible_points.push_back(kPoints);
    o.xyz.middleRows(k * kPoints, kPoints) = box_cloud(p.scene.initial[k]);
  }
  o.rgb.setZero(o.xyz.rows(), 3);
  p.observations = {o};
  return p;
}

// Signed distance of two axis-aligned boxes of half width kHalf whose centres differ by (dx, dy)
// (same base height, tall): the gap, or minus the smaller horizontal overlap.
double box_distance(double dx, double dy) {
  const double gx = std::abs(dx) - 2 * kHalf, gy = std::abs(dy) - 2 * kHalf;
  if (gx > 0 || gy > 0) return std::hypot(std::max(gx, 0.0), std::max(gy, 0.0));
  return std::max(gx, gy);
}

TEST(CollisionPairs, LabelsAreTheTrueShapesCollisionAtTheTranslatedPose) {
  const sim::Problem p = box_problem();
  train::PairSamplingParams params;
  params.pairs_per_problem = 120;
  train::PairStats stats;
  const train::PairSet set = train::make_problem_pairs(p, 3, params, 11, stats);
  ASSERT_EQ(set.size(), 120u);
  EXPECT_EQ(stats.pairs, 120);
  EXPECT_EQ(set.points, kPoints);
  EXPECT_EQ(set.num_clouds(), 2u);  // both boxes of the one view, each stored once
  sim::World world = sim::build_world(p.scene, p.scene.initial);
  int checked_near = 0;
  for (const auto& q : set.pairs) {
    const int a = set.refs[q.moved].instance, b = set.refs[q.other].instance;
    ASSERT_NE(a, b);
    EXPECT_EQ(set.refs[q.moved].problem, 3);
    // The moved cloud is its view's cloud shifted by the translation.
    EXPECT_TRUE(set.moved_cloud(q).isApprox(
        box_cloud(p.scene.initial[a - 1]).rowwise() + q.translation.transpose(), 1e-6f));
    Eigen::Isometry3d pose = p.scene.initial[a - 1].isometry();
    pose.pretranslate(q.translation.cast<double>());
    world.set_pose(a, pose);
    EXPECT_EQ(q.collides, world.collides(a, b)) << "distance " << q.distance;
    world.set_pose(a, p.scene.initial[a - 1]);
    // Known geometry: centre offset after the move -> analytic signed distance.
    const double dx = p.scene.initial[a - 1].x + q.translation.x() - p.scene.initial[b - 1].x;
    const double dy = p.scene.initial[a - 1].y + q.translation.y() - p.scene.initial[b - 1].y;
    const double d = box_distance(dx, dy);
    if (d < train::kPairDistanceCap) {
      EXPECT_NEAR(q.distance, d, 2e-4) << dx << " " << dy;
    } else {
      EXPECT_GE(q.distance, train::kPairDistanceCap);  // a lower bound beyond the cap
    }
    if (std::abs(d + sim::kContactTolerance) > 1e-4) {  // not on the label's boundary
      EXPECT_EQ(q.collides, d < -sim::kContactTolerance) << d;
    }
    checked_near += std::abs(d) < 0.005;
  }
  EXPECT_GT(checked_near, 10);  // the test did look at pairs near contact
}

TEST(CollisionPairs, BalancedAndConcentratedNearContact) {
  const sim::Problem p = box_problem(3);
  train::PairSamplingParams params;
  params.pairs_per_problem = 600;
  params.views_per_problem = 1;
  train::PairStats stats;
  const train::PairSet set = train::make_problem_pairs(p, 0, params, 5, stats);
  ASSERT_GT(set.size(), 590u);
  int colliding = 0, within_2cm = 0, near = 0;
  std::vector<double> near_abs;
  for (const auto& q : set.pairs) {
    colliding += q.collides;
    within_2cm += std::abs(q.distance) < 0.02;
    switch (q.kind) {
      case train::PairKind::kNear:
        ++near;
        near_abs.push_back(std::abs(q.distance));
        EXPECT_LE(std::abs(q.distance), params.near_max + 1e-3);
        break;
      case train::PairKind::kFar:
        EXPECT_FALSE(q.collides);
        EXPECT_GE(q.distance, params.far_min - 1e-3);
        EXPECT_LE(q.distance, params.far_max + 1e-3);
        break;
      case train::PairKind::kDeep:
        EXPECT_TRUE(q.collides);  // solid boxes overlapping by 2-6 cm along the approach
        EXPECT_LT(q.distance, -0.005);
        break;
    }
  }
  const double n = static_cast<double>(set.size());
  EXPECT_NEAR(colliding / n, 0.5, 0.07);
  EXPECT_NEAR(near / n, params.near_fraction, 0.06);
  // Laplace(0, 1 cm) offsets: P(|x| < 2 cm) = 1 - e^-2 = 0.86 of the near pairs, so at least
  // 0.6 of all.
  EXPECT_GT(within_2cm / n, 0.5);
  std::nth_element(near_abs.begin(), near_abs.begin() + near_abs.size() / 2, near_abs.end());
  // |d| <= |offset| (1-Lipschitz), offsets have the Laplace median near_scale ln 2.
  const double median = near_abs[near_abs.size() / 2];
  EXPECT_LT(median, params.near_scale * std::log(2.0) + 5e-4);
  EXPECT_GT(median, 0.002);
  EXPECT_EQ(stats.by_kind[0] + stats.by_kind[1] + stats.by_kind[2], stats.pairs);
}

TEST(CollisionPairs, DeterministicGivenTheSeed) {
  const sim::Problem p = box_problem(3);
  train::PairSamplingParams params;
  params.pairs_per_problem = 20;
  train::PairStats s1, s2, s3;
  const auto a = train::make_problem_pairs(p, 0, params, 9, s1);
  const auto b = train::make_problem_pairs(p, 0, params, 9, s2);
  const auto c = train::make_problem_pairs(p, 0, params, 10, s3);
  ASSERT_EQ(a.size(), b.size());
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.pairs[i].translation, b.pairs[i].translation);
    EXPECT_EQ(a.pairs[i].distance, b.pairs[i].distance);
    if (i < c.size()) differs |= a.pairs[i].translation != c.pairs[i].translation;
  }
  EXPECT_TRUE(differs) << "another seed must give other pairs";
}

TEST(CollisionPairs, AfterStepViewsUseTheExpertsPoses) {
  sim::Problem p = box_problem(2);
  sim::ExpertStep s;
  s.object = 1;
  s.from = p.scene.initial[1];
  s.to = {0.3, -0.2, 0.5};
  p.steps = {s};
  p.scene.target = {p.scene.initial[0], s.to};
  sim::Observation after = p.observations[0];
  after.kind = sim::Observation::Kind::kAfterStep;
  after.step = 0;
  p.observations.push_back(p.observations[0]);  // [1] target (poses as the scene says)
  p.observations[1].kind = sim::Observation::Kind::kTarget;
  p.observations.push_back(after);
  const auto poses = train::observation_poses(p, 2);
  EXPECT_EQ(poses[0], p.scene.initial[0]);
  EXPECT_EQ(poses[1], s.to);
  EXPECT_EQ(train::observation_poses(p, 1)[1], s.to);
  EXPECT_EQ(train::observation_poses(p, 0)[1], p.scene.initial[1]);
  EXPECT_THROW(train::observation_poses(p, 3), Error);
}

TEST(CollisionPairs, BadParametersAreNamed) {
  train::PairSamplingParams params;
  params.near_fraction = 0.8;
  params.far_fraction = 0.3;
  try {
    params.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pairs.near_fraction"), std::string::npos) << e.what();
  }
}

TEST(CollisionBatch, InputsDependOnTheKeyNotTheBatch) {
  const sim::Problem p = box_problem(3);
  train::PairSamplingParams params;
  params.pairs_per_problem = 6;
  train::PairStats stats;
  const auto set = train::make_problem_pairs(p, 0, params, 1, stats);
  const Rng base(4);
  const auto whole = train::collision_batch(set, {0, 1, 2}, {10, 11, 12}, 24, base, true, false);
  const auto one = train::collision_batch(set, {1}, {11}, 24, base, true, false);
  ASSERT_EQ(whole.num_clouds(), 3);
  EXPECT_EQ(whole.cloud_size(1), 24);
  EXPECT_TRUE(whole.pos.middleRows(24, 24) == one.pos);
  EXPECT_TRUE(whole.features.middleRows(24, 24) == one.features);
  // Mask column: both objects present in a sample of 24 of the 32 points.
  EXPECT_GT(one.features.sum(), 0);
  EXPECT_LT(one.features.sum(), 24);
  const auto y = train::collision_labels(set, {0, 1, 2});
  for (int k = 0; k < 3; ++k) EXPECT_EQ(y(k, 0), set.pairs[k].collides ? 1.0f : 0.0f);
}

}  // namespace
}  // namespace nerp
