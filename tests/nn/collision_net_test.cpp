// PointNet++ collision net: sampling and grouping properties, normalisation, the network input,
// gradients, batching, invariances, bad input, and parity with the PyTorch reference
// (tools/make_fixtures.py, collision_fixture).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "autograd/gradcheck.h"
#include "nn/collision_net.h"
#include "nn/point_sampling.h"
#include "nn/state_dict.h"
#include "nn_test_util.h"

namespace nerp {
namespace {

using ag::Var;

const std::string kDir = NERP_TEST_DATA;

// (n, 3) points of a Gaussian blob.
MatD blob(Rng& rng, int n, const Vec3d& centre, double spread) {
  MatD p(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) p(i, k) = centre[k] + spread * rng.normal();
  return p;
}

double sq_dist(const MatD& p, Index i, Index j) {
  return (p.row(i) - p.row(j)).squaredNorm();
}

// A network small enough for a gradcheck, with a one-layer SA2 MLP and a low neighbour cap.
nn::CollisionNetConfig tiny_config() {
  nn::CollisionNetConfig c;
  c.max_neighbours = 4;
  c.sa1_hidden = {5, 6};
  c.sa2_hidden = {7};
  c.global_hidden = {6, 5};
  c.head_hidden = {4};
  return c;
}

// One cloud of the network input from two blobs (moved, other), seeded.
nn::PointCloud<double> pair_cloud(std::uint64_t seed, int p0, int p1, int budget = 512) {
  Rng rng(seed);
  const MatD moved = blob(rng, p0, Vec3d(0.1, 0, 0.05), 0.04);
  const MatD other = blob(rng, p1, Vec3d(0.15, 0.02, 0.05), 0.04);
  return nn::collision_input<double>(moved, other, budget, rng);
}

TEST(FarthestPointSampling, StartsAtTheFirstPointAndPicksGreedilyFarthest) {
  Rng rng(1);
  const MatD p = blob(rng, 57, Vec3d::Zero(), 1.0);
  const auto idx = nn::farthest_point_sampling<double>(p, 0.5);
  ASSERT_EQ(idx.size(), 29u);  // ceil(0.5 * 57)
  EXPECT_EQ(idx[0], 0);
  EXPECT_EQ(std::set<std::int32_t>(idx.begin(), idx.end()).size(), idx.size());
  for (std::size_t k = 1; k < idx.size(); ++k) {
    // idx[k] maximises the distance to {idx[0..k)} over all points.
    auto to_set = [&](Index i) {
      double d = 1e300;
      for (std::size_t m = 0; m < k; ++m) d = std::min(d, sq_dist(p, i, idx[m]));
      return d;
    };
    const double chosen = to_set(idx[k]);
    for (Index i = 0; i < p.rows(); ++i) EXPECT_LE(to_set(i), chosen) << "pick " << k;
  }
  EXPECT_EQ(nn::farthest_point_sampling<double>(p, 0.5), idx);  // deterministic
}

TEST(FarthestPointSampling, OnALineTakesTheEndsThenTheMiddles) {
  MatD p = MatD::Zero(11, 3);
  for (int i = 0; i < 11; ++i) p(i, 0) = i;
  EXPECT_EQ(nn::farthest_point_sampling<double>(p, 0.3),
            (std::vector<std::int32_t>{0, 10, 5, 2}));  // ties -> lowest index (2, not 3, 7, 8)
  EXPECT_EQ(nn::fps_sample_count(11, 0.3), 4);
  EXPECT_EQ(nn::fps_sample_count(512, 0.5), 256);
  EXPECT_EQ(nn::fps_sample_count(256, 0.25), 64);
  EXPECT_EQ(nn::fps_sample_count(1, 0.25), 1);
}

TEST(FarthestPointSampling, RepeatsTheFirstPointWhenPointsRunOut) {
  const MatD p = MatD::Ones(4, 3);  // one distinct point: every distance is 0
  EXPECT_EQ(nn::farthest_point_sampling<double>(p, 1.0),
            (std::vector<std::int32_t>{0, 0, 0, 0}));  // torch.argmax of zeros is 0
}

TEST(BallQuery, FirstNeighboursInIndexOrderWithinTheRadius) {
  Rng rng(2);
  const MatD p = blob(rng, 300, Vec3d::Zero(), 0.5);
  const std::vector<std::int32_t> centroids = {0, 17, 123, 299};
  for (int cap : {1, 5, 64, 1000}) {
    const auto lists = nn::ball_query<double>(p, centroids, 0.4, cap);
    ASSERT_EQ(lists.num_lists(), 4);
    lists.check(p.rows(), "ball query");
    for (int s = 0; s < 4; ++s) {
      std::vector<std::int32_t> want;  // brute force: every point inside, in index order
      for (Index i = 0; i < p.rows(); ++i)
        if (sq_dist(p, i, centroids[s]) < 0.16) want.push_back(static_cast<std::int32_t>(i));
      if (static_cast<int>(want.size()) > cap) want.resize(cap);
      const std::vector<std::int32_t> got(lists.items.begin() + lists.offsets[s],
                                          lists.items.begin() + lists.offsets[s + 1]);
      EXPECT_EQ(got, want) << "centroid " << centroids[s] << " cap " << cap;
      EXPECT_GE(got.size(), 1u);
    }
  }
  ag::IndexLists shifted;
  nn::append_ball_query<double>(p, centroids, 0.4, 64, 1000, shifted);
  const auto plain = nn::ball_query<double>(p, centroids, 0.4, 64);
  EXPECT_EQ(shifted.offsets, plain.offsets);
  for (std::size_t k = 0; k < plain.items.size(); ++k)
    EXPECT_EQ(shifted.items[k], plain.items[k] + 1000);
}

TEST(NormalizeScale, CentresAtTheMeanAndScalesTheLargestCoordinateBelowOne) {
  Rng rng(3);
  const MatD p = blob(rng, 40, Vec3d(3, -2, 1), 0.2);
  const MatD q = nn::normalize_scale<double>(p);
  ASSERT_EQ(q.rows(), 40);
  EXPECT_LT(q.colwise().mean().norm(), 1e-14);
  EXPECT_NEAR(q.cwiseAbs().maxCoeff(), 0.999999, 1e-14);
  // A similarity transform: q = (p - mean) * s.
  const double s = q(0, 0) / (p(0, 0) - p.col(0).mean());
  const MatD centred = p.rowwise() - p.colwise().mean();
  EXPECT_LT((q - centred * s).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(nn::normalize_scale<double>(MatD::Constant(1, 3, 5.0)), MatD::Zero(1, 3));
}

TEST(CollisionInput, UnionWithMaskSubsampledAndNormalised) {
  Rng rng(4);
  const MatD moved = blob(rng, 30, Vec3d(0, 0, 0), 0.05);
  const MatD other = blob(rng, 50, Vec3d(0.1, 0, 0), 0.05);
  Rng a(7), b(7);
  const auto all = nn::collision_input<double>(moved, other, 512, a);
  ASSERT_EQ(all.pos.rows(), 80);
  ASSERT_EQ(all.features.cols(), 1);
  EXPECT_EQ(all.features.sum(), 50.0);  // one 1 per point of the other cloud
  EXPECT_NEAR(all.pos.cwiseAbs().maxCoeff(), 0.999999, 1e-14);
  // Every point is there once: undo the normalisation and match each row to its source.
  const MatD both = [&] {
    MatD u(80, 3);
    u << moved, other;
    return u;
  }();
  const MatD centred = both.rowwise() - both.colwise().mean();
  const double s = 0.999999 / centred.cwiseAbs().maxCoeff();
  std::set<Index> seen;
  for (Index k = 0; k < 80; ++k) {
    Index best = 0;
    for (Index i = 0; i < 80; ++i)
      if ((centred.row(i) * s - all.pos.row(k)).norm() <
          (centred.row(best) * s - all.pos.row(k)).norm())
        best = i;
    EXPECT_LT((centred.row(best) * s - all.pos.row(k)).norm(), 1e-12);
    EXPECT_EQ(all.features(k, 0), best < 30 ? 0.0 : 1.0);
    seen.insert(best);
  }
  EXPECT_EQ(seen.size(), 80u);
  const auto again = nn::collision_input<double>(moved, other, 512, b);
  EXPECT_EQ(again.pos, all.pos);  // seeded
  const auto sub = nn::collision_input<double>(moved, other, 64, a);
  EXPECT_EQ(sub.pos.rows(), 64);
  EXPECT_EQ(sub.features.rows(), 64);
}

TEST(CollisionInput, GapColumnIsTheScaledDistanceToTheOtherCloud) {
  // Two clouds 3 cm apart along x (moved at x <= 0, other at x >= 0.03) plus one far point.
  MatD moved(3, 3), other(3, 3);
  moved << 0, 0, 0, -0.01, 0, 0, -0.2, 0, 0;
  other << 0.03, 0, 0, 0.04, 0, 0, 0.03, 0.004, 0;
  Rng a(3), b(3);
  const auto plain = nn::collision_input<double>(moved, other, 512, a);
  const auto gap = nn::collision_input<double>(moved, other, 512, b, /*gap_feature=*/true);
  ASSERT_EQ(gap.features.cols(), 2);
  EXPECT_EQ(gap.pos, plain.pos);  // the same draws, the same points
  EXPECT_EQ(gap.features.col(0), plain.features.col(0));
  // Expected column per source point, found through the mask and the x order of the points.
  std::multiset<double> want = {0.03 / nn::kGapRange,
                                0.04 / nn::kGapRange,
                                1.0,  // moved
                                0.03 / nn::kGapRange,
                                0.04 / nn::kGapRange,  // other
                                std::hypot(0.03, 0.004) / nn::kGapRange};
  std::multiset<double> got;
  for (Index k = 0; k < 6; ++k) got.insert(gap.features(k, 1));
  ASSERT_EQ(got.size(), want.size());
  for (auto g = got.begin(), w = want.begin(); g != got.end(); ++g, ++w) EXPECT_NEAR(*g, *w, 1e-12);
  // The far moved point is clipped at kGapRange: exactly 1.
  EXPECT_EQ(gap.features.col(1).maxCoeff(), 1.0);
  // A net built for the column refuses an input without it, naming the count.
  Rng init(0);
  nn::CollisionNetConfig c = tiny_config();
  c.gap_feature = true;
  c.in_features = 2;
  const nn::CollisionNet<double> net(c, init);
  EXPECT_NO_THROW(net.forward(nn::PointCloudBatch<double>::build({gap})));
  EXPECT_THROW(net.forward(nn::PointCloudBatch<double>::build({plain})), ShapeError);
}

TEST(CollisionNet, ParameterNamesAndShapesFollowThePaper) {
  Rng rng(0);
  nn::CollisionNet<float> net(nn::CollisionNetConfig{}, rng);
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& p : net.named_parameters()) shapes[p.name] = p.shape;
  EXPECT_EQ(shapes.at("sa1.mlp.layers.0.weight"), (std::vector<std::int64_t>{32, 4}));
  EXPECT_EQ(shapes.at("sa1.mlp.layers.2.weight"), (std::vector<std::int64_t>{64, 32}));
  EXPECT_EQ(shapes.at("sa2.mlp.layers.0.weight"), (std::vector<std::int64_t>{128, 67}));
  EXPECT_EQ(shapes.at("sa2.mlp.layers.1.bias"), (std::vector<std::int64_t>{128}));
  EXPECT_EQ(shapes.at("global_sa.mlp.layers.0.weight"), (std::vector<std::int64_t>{256, 131}));
  EXPECT_EQ(shapes.at("global_sa.mlp.layers.1.weight"), (std::vector<std::int64_t>{512, 256}));
  EXPECT_EQ(shapes.at("head.layers.0.weight"), (std::vector<std::int64_t>{256, 512}));
  EXPECT_EQ(shapes.at("head.layers.2.weight"), (std::vector<std::int64_t>{1, 128}));
  EXPECT_EQ(shapes.size(), 20u);
  EXPECT_EQ(net.num_parameters(), 358273);
}

TEST(CollisionNet, GradcheckOnATinyBatchOfTwoClouds) {
  Rng rng(5);
  nn::CollisionNet<double> net(tiny_config(), rng);
  const auto batch = nn::PointCloudBatch<double>::build({pair_cloud(1, 6, 7), pair_cloud(2, 5, 4)});
  const MatD targets = (MatD(2, 1) << 1, 0).finished();
  std::vector<Var<double>> params;
  for (const auto& p : net.named_parameters()) params.push_back(*p.var);
  // The parameters are shared handles: gradcheck perturbs the net's own weights.
  const auto res = ag::gradcheck(
      [&](std::vector<Var<double>>&) { return ag::bce_with_logits(net.forward(batch), targets); },
      params);
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(CollisionNet, ABatchComputesWhatItsCloudsDoOneByOne) {
  Rng rng(6);
  nn::CollisionNet<double> net(tiny_config(), rng);
  const std::vector<nn::PointCloud<double>> clouds = {pair_cloud(3, 20, 13), pair_cloud(4, 3, 2),
                                                      pair_cloud(5, 31, 40)};
  const Var<double> all = net.forward(nn::PointCloudBatch<double>::build(clouds));
  ASSERT_EQ(all.rows(), 3);
  ASSERT_EQ(all.cols(), 1);
  for (int b = 0; b < 3; ++b) {
    const Var<double> one = net.forward(nn::PointCloudBatch<double>::build({clouds[b]}));
    EXPECT_NEAR(one.value()(0, 0), all.value()(b, 0), 1e-12) << "cloud " << b;
  }
}

TEST(CollisionNet, InferenceInBlocksOfCentroidsComputesTheSameLogits) {
  // Without gradients SetAbstraction pools ~8192 pairs at a time; these clouds give several
  // blocks in SA1.
  Rng rng(14);
  nn::CollisionNetConfig c = tiny_config();
  c.max_neighbours = 64;
  nn::CollisionNet<double> net(c, rng);
  const auto batch = nn::PointCloudBatch<double>::build(
      {pair_cloud(15, 300, 300), pair_cloud(16, 400, 200), pair_cloud(17, 250, 350)});
  const Var<double> recorded = net.forward(batch);
  ag::NoGradGuard no_grad;
  const Var<double> blocked = net.forward(batch);
  EXPECT_LT((recorded.value() - blocked.value()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CollisionNet, InvariantToPointOrderThatKeepsTheFirstPointWhenNothingIsTruncated) {
  // FPS depends on the order only through its start (point 0) and ties, and the ball query only
  // through truncation: with the first point fixed and at most max_neighbours points per cloud,
  // the network sees the same sets. (With truncation, or another first point, it does not.)
  Rng rng(7);
  nn::CollisionNetConfig c = tiny_config();
  c.max_neighbours = 64;
  nn::CollisionNet<double> net(c, rng);
  const auto cloud = pair_cloud(8, 20, 20);
  std::vector<int> perm(40);
  std::iota(perm.begin(), perm.end(), 0);
  Rng shuffle(9);
  std::vector<int> tail(perm.begin() + 1, perm.end());
  shuffle.shuffle(tail);
  std::copy(tail.begin(), tail.end(), perm.begin() + 1);
  nn::PointCloud<double> permuted{MatD(40, 3), MatD(40, 1)};
  for (int k = 0; k < 40; ++k) {
    permuted.pos.row(k) = cloud.pos.row(perm[k]);
    permuted.features.row(k) = cloud.features.row(perm[k]);
  }
  const double a = net.forward(nn::PointCloudBatch<double>::build({cloud})).item();
  const double b = net.forward(nn::PointCloudBatch<double>::build({permuted})).item();
  EXPECT_NEAR(a, b, 1e-12);
}

TEST(GlobalSetAbstraction, InvariantToAnyPointOrder) {
  Rng rng(10);
  nn::GlobalSetAbstraction<double> gsa({2 + 3, 6, 4}, rng);
  const MatD pos = blob(rng, 25, Vec3d::Zero(), 0.5);
  MatD x(25, 2);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = rng.normal();
  std::vector<std::int32_t> perm(25);
  std::iota(perm.begin(), perm.end(), 0);
  rng.shuffle(perm);
  MatD pos_p(25, 3), x_p(25, 2);
  for (int k = 0; k < 25; ++k) {
    pos_p.row(k) = pos.row(perm[k]);
    x_p.row(k) = x.row(perm[k]);
  }
  const auto a = gsa.forward({Var<double>(x), pos, {0, 25}});
  const auto b = gsa.forward({Var<double>(x_p), pos_p, {0, 25}});
  EXPECT_LT((a.value() - b.value()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(CollisionNet, BadInputIsAnError) {
  Rng rng(11);
  nn::CollisionNet<double> net(tiny_config(), rng);
  const MatD ok = blob(rng, 5, Vec3d::Zero(), 0.1);
  EXPECT_THROW(nn::collision_input<double>(MatD(0, 3), ok, 64, rng), ShapeError);
  EXPECT_THROW(nn::collision_input<double>(ok, MatD(4, 2), 64, rng), ShapeError);
  EXPECT_THROW(nn::collision_input<double>(ok, ok, 0, rng), Error);
  EXPECT_THROW(nn::farthest_point_sampling<double>(MatD(0, 3), 0.5), ShapeError);
  EXPECT_THROW(nn::farthest_point_sampling<double>(MatD::Zero(4, 2), 0.5), ShapeError);
  EXPECT_THROW(nn::farthest_point_sampling<double>(ok, 0.0), Error);
  EXPECT_THROW(nn::ball_query<double>(ok, {5}, 0.4, 64), Error);
  MatD bad = ok;
  bad(2, 1) = std::nan("");
  EXPECT_THROW(nn::farthest_point_sampling<double>(bad, 0.5), Error);

  const auto good = pair_cloud(12, 4, 4);
  EXPECT_THROW(nn::PointCloudBatch<double>::build({}), ShapeError);
  EXPECT_THROW(nn::PointCloudBatch<double>::build({good, {MatD(0, 3), MatD(0, 1)}}), ShapeError);
  EXPECT_THROW(nn::PointCloudBatch<double>::build({{MatD::Zero(3, 2), MatD::Zero(3, 1)}}),
               ShapeError);
  EXPECT_THROW(nn::PointCloudBatch<double>::build({{good.pos, MatD::Zero(7, 1)}}), ShapeError);
  auto two_features = nn::PointCloudBatch<double>::build({{good.pos, MatD::Zero(8, 2)}});
  EXPECT_THROW(net.forward(two_features), ShapeError);
  auto hand_made = nn::PointCloudBatch<double>::build({good});
  hand_made.offsets = {0, 3, 3, 8};  // an empty cloud in the middle
  EXPECT_THROW(net.forward(hand_made), ShapeError);
}

// The network of tools/make_fixtures.py, collision_config().
nn::CollisionNetConfig fixture_config() {
  nn::CollisionNetConfig c;
  c.max_neighbours = 8;
  c.sa1_hidden = {8, 8, 16};
  c.sa2_hidden = {16, 12};
  c.global_hidden = {16, 24};
  c.head_hidden = {16, 8};
  return c;
}

template <typename T>
class CollisionParity : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(CollisionParity, Scalars);

TYPED_TEST(CollisionParity, LogitsAndGradientsMatchPyTorch) {
  using T = TypeParam;
  const double tol = sizeof(T) == 8 ? 1e-10 : 1e-5;
  const auto f = safetensors::read(kDir + "/collision.safetensors");
  ASSERT_EQ(f.metadata.at("max_neighbours"), "8");
  Rng rng(0);
  nn::CollisionNet<T> net(fixture_config(), rng);
  nn::load_parameters(net, f, "collision.safetensors", "param.");

  std::vector<nn::PointCloud<T>> clouds;
  for (int b = 0; b < 2; ++b) {
    const std::string c = "cloud" + std::to_string(b);
    const MatT<T> moved = test::fixture_matrix<T>(f, c + ".moved");
    const MatT<T> other = test::fixture_matrix<T>(f, c + ".other");
    MatT<T> both(moved.rows() + other.rows(), 3);
    both << moved, other;
    nn::PointCloud<T> cloud{nn::normalize_scale<T>(both), MatT<T>(both.rows(), 1)};
    cloud.features.topRows(moved.rows()).setZero();
    cloud.features.bottomRows(other.rows()).setOnes();
    test::expect_close(cloud.pos, test::fixture_matrix<double>(f, c + ".pos"), tol, tol,
                       c + " normalised");
    // Sampling as the reference does it (an independent check of FPS on real input).
    const auto sa1 = nn::farthest_point_sampling<T>(cloud.pos, 0.5);
    const MatT<double> want1 = test::fixture_matrix<double>(f, c + ".sa1_centroids");
    ASSERT_EQ(static_cast<Index>(sa1.size()), want1.size());
    for (std::size_t k = 0; k < sa1.size(); ++k) EXPECT_EQ(sa1[k], want1(0, k)) << c;
    MatT<T> level1(sa1.size(), 3);
    for (std::size_t k = 0; k < sa1.size(); ++k) level1.row(k) = cloud.pos.row(sa1[k]);
    const auto sa2 = nn::farthest_point_sampling<T>(level1, 0.25);
    const MatT<double> want2 = test::fixture_matrix<double>(f, c + ".sa2_centroids");
    ASSERT_EQ(static_cast<Index>(sa2.size()), want2.size());
    for (std::size_t k = 0; k < sa2.size(); ++k) EXPECT_EQ(sa2[k], want2(0, k)) << c;
    clouds.push_back(std::move(cloud));
  }
  const Var<T> logits = net.forward(nn::PointCloudBatch<T>::build(clouds));
  test::expect_close(logits.value(), test::fixture_matrix<double>(f, "logits"), tol, tol, "logits");
  Var<T> loss = ag::bce_with_logits(logits, test::fixture_matrix<T>(f, "targets"));
  EXPECT_NEAR(loss.item(), test::fixture_matrix<double>(f, "loss")(0, 0), tol);
  loss.backward();
  for (const auto& p : net.named_parameters()) {
    ASSERT_TRUE(p.var->has_grad()) << p.name;
    const MatT<double> want = test::fixture_matrix<double>(f, "grad." + p.name);
    test::expect_close(p.var->grad(), want.reshaped<Eigen::RowMajor>(p.var->rows(), p.var->cols()),
                       tol, tol, "grad." + p.name);
  }
}

TEST(CollisionNet, FloatForwardOnThePlannersInputIsFinite) {
  Rng rng(13);
  nn::CollisionNet<float> net(nn::CollisionNetConfig{}, rng);
  std::vector<nn::PointCloud<float>> clouds;
  for (int b = 0; b < 2; ++b) {
    const MatT<float> moved = blob(rng, 700, Vec3d(0, 0, 0), 0.05).cast<float>();
    const MatT<float> other = blob(rng, 400, Vec3d(0.08, 0, 0), 0.05).cast<float>();
    clouds.push_back(nn::collision_input<float>(moved, other, 512, rng));
  }
  ag::NoGradGuard no_grad;
  const Var<float> logits = net.forward(nn::PointCloudBatch<float>::build(clouds));
  ASSERT_EQ(logits.rows(), 2);
  EXPECT_TRUE(logits.value().allFinite());
}

}  // namespace
}  // namespace nerp
