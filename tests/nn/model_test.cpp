// The NeRP core model: gradients of the joint loss, permutation equivariance, batching.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "nn/mlp.h"
#include "nn_test_util.h"

namespace nerp {
namespace {

using ag::Var;

MatD random_features(Rng& rng, Index n, Index cols = 6) {
  MatD x(n, cols);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = rng.uniform(-0.5, 0.5);
  return x;
}

nn::NerpTargets<double> random_targets(Rng& rng, const std::vector<int>& counts) {
  nn::NerpTargets<double> t;
  const Index g = static_cast<Index>(counts.size());
  t.delta.resize(g, 3);
  t.goal.resize(g, 1);
  for (Index i = 0; i < g; ++i) {
    t.selected.push_back(static_cast<std::int32_t>(rng.below(counts[i])));
    for (int c = 0; c < 3; ++c) t.delta(i, c) = rng.uniform(-0.3, 0.3);
    t.goal(i, 0) = static_cast<double>(i % 2);
  }
  return t;
}

TEST(NerpModel, HasThePaperArchitectureAtDefaultSizes) {
  Rng rng(0);
  nn::NerpModel<float> m(nn::NerpNetConfig{}, rng);
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& p : m.named_parameters()) shapes[p.name] = p.shape;
  EXPECT_EQ(shapes["encoder.conv1.0.lin_self.weight"], (std::vector<std::int64_t>{512, 6}));
  EXPECT_EQ(shapes["encoder.conv2.0.lin_neigh.weight"], (std::vector<std::int64_t>{512, 513}));
  EXPECT_EQ(shapes["encoder.readout.weight"], (std::vector<std::int64_t>{512, 1536}));
  EXPECT_EQ(shapes["selector.layers.2.weight"], (std::vector<std::int64_t>{1, 256}));
  EXPECT_EQ(shapes["delta.layers.1.weight"], (std::vector<std::int64_t>{384, 512}));
  EXPECT_EQ(shapes["delta.layers.4.weight"], (std::vector<std::int64_t>{3, 128}));
  EXPECT_EQ(shapes["goal.layers.0.weight"], (std::vector<std::int64_t>{512, 515}));
  EXPECT_EQ(shapes["goal.layers.2.bias"], (std::vector<std::int64_t>{1}));
  EXPECT_EQ(shapes.count("encoder.conv1.0.lin_neigh.bias"), 0u);
}

TEST(NerpModel, JointLossGradientsMatchFiniteDifferences) {
  Rng rng(1);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(test::small_config(), init);
  model.train();  // dropout on, with the same mask stream for every evaluation
  const std::vector<int> counts{4, 1, 2, 3};
  const auto batch = nn::GraphBatch::build(counts);
  const auto targets = random_targets(rng, counts);
  std::vector<Var<double>> inputs;
  for (const auto& p : model.named_parameters()) inputs.push_back(*p.var);
  inputs.push_back(Var<double>(random_features(rng, batch.num_nodes()), true));
  auto f = [&](std::vector<Var<double>>& v) {
    Rng mask(77);
    return model.loss(batch, v.back(), targets, mask).total;
  };
  const auto res = ag::gradcheck(f, inputs, 1e-6, 1e-5, 1e-8);
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(NerpModel, EncoderIsPermutationEquivariant) {
  Rng rng(2);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(test::small_config(), init);
  const auto batch = nn::GraphBatch::build({5});
  const MatD x = random_features(rng, 5);
  const std::vector<std::int32_t> perm{3, 0, 4, 1, 2};
  MatD xp(5, 6);
  for (int i = 0; i < 5; ++i) xp.row(i) = x.row(perm[i]);
  const MatD z = model.encode(batch, Var<double>(x)).value();
  const MatD zp = model.encode(batch, Var<double>(xp)).value();
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(zp.row(i).isApprox(z.row(perm[i]), 1e-12)) << i;
}

TEST(NerpModel, BatchedForwardEqualsGraphByGraph) {
  Rng rng(3);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(test::small_config(), init);
  const std::vector<int> counts{2, 5, 1, 3};
  const auto batch = nn::GraphBatch::build(counts);
  const MatD x = random_features(rng, batch.num_nodes());
  const MatD z = model.encode(batch, Var<double>(x)).value();
  for (std::size_t g = 0; g < counts.size(); ++g) {
    const auto single = nn::GraphBatch::build({counts[g]});
    const MatD zg =
        model.encode(single, Var<double>(MatD(x.middleRows(batch.node_offset[g], counts[g]))))
            .value();
    EXPECT_TRUE(zg.isApprox(z.middleRows(batch.node_offset[g], counts[g]), 1e-12)) << g;
  }
}

TEST(NerpModel, ProposalsDifferPerReplicaOnlyWithDropout) {
  Rng rng(4);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(test::small_config(), init);
  model.eval();
  MatD z_row(1, 8);
  for (Index i = 0; i < 8; ++i) z_row(0, i) = rng.uniform(-1, 1);
  const Var<double> replicas(z_row.replicate(6, 1));  // B = 6 copies of one embedding
  Rng drop(5);
  const MatD v = MatD::Zero(6, 6);  // node features: read only with relative_delta
  const MatD stochastic = model.propose(replicas, v, true, drop).value();
  const MatD deterministic = model.propose(replicas, v, false, drop).value();
  EXPECT_FALSE(stochastic.row(0).isApprox(stochastic.row(1)));
  for (int b = 1; b < 6; ++b) EXPECT_TRUE(deterministic.row(b) == deterministic.row(0));
}

nn::NerpNetConfig scaled_relative_config() {
  nn::NerpNetConfig c = test::small_config();
  c.coordinate_scale = 0.1;
  c.relative_delta = true;
  c.storage_delta_weight = 3;
  return c;
}

// Eq. 6's mean with storage moves weighted: Σ w_g ||δ_g - δ̄_g|| / Σ w_g, from the loss's own δ.
TEST(NerpModel, StorageDeltaWeightWeighsStorageMovesInTheMean) {
  Rng rng(14);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(scaled_relative_config(), init);
  model.eval();
  const std::vector<int> counts{3, 2, 4, 2};
  const auto batch = nn::GraphBatch::build(counts);
  const auto targets = random_targets(rng, counts);  // goal = 0, 1, 0, 1
  const Var<double> x(random_features(rng, batch.num_nodes()));
  Rng r(3);
  const auto loss = model.loss(batch, x, targets, r);
  double num = 0, den = 0;
  for (Index g = 0; g < 4; ++g) {
    const double w = targets.goal(g, 0) > 0.5 ? 1.0 : 3.0;
    num += w * (loss.delta_pred.value().row(g) - targets.delta.row(g)).norm();
    den += w;
  }
  EXPECT_NEAR(loss.delta.item(), num / den, 1e-12);
}

// The joint loss of a model built from `config` against finite differences, in double
// precision with dropout on (its masks drawn from one fixed seed per evaluation).
void expect_loss_gradients_match(const nn::NerpNetConfig& config, std::uint64_t seed,
                                 std::uint64_t mask_seed) {
  Rng rng(seed);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(config, init);
  model.train();
  const std::vector<int> counts{4, 1, 2, 3};
  const auto batch = nn::GraphBatch::build(counts);
  auto targets = random_targets(rng, counts);
  std::vector<Var<double>> inputs;
  for (const auto& p : model.named_parameters()) inputs.push_back(*p.var);
  const Var<double> x(random_features(rng, batch.num_nodes(), config.node_columns()));
  auto f = [&](std::vector<Var<double>>&) {
    Rng mask(mask_seed);
    return model.loss(batch, x, targets, mask).total;
  };
  const auto res = ag::gradcheck(f, inputs, 1e-6, 1e-5, 1e-8);
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(NerpModel, ScaledRelativeLossGradientsMatchFiniteDifferences) {
  expect_loss_gradients_match(scaled_relative_config(), 11, 77);
}

// Scene-centred inputs: moving the whole scene on the table changes nothing the nets output
// (δ is a difference of positions, so it is unchanged too).
TEST(NerpModel, ScaledModelIsInvariantToSceneTranslation) {
  Rng rng(12);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(scaled_relative_config(), init);
  const auto batch = nn::GraphBatch::build({4, 3});
  const MatD x = random_features(rng, 7);
  MatD shifted = x;
  for (Index i = 0; i < 4; ++i)
    shifted.row(i) += (Eigen::Matrix<double, 1, 6>() << 0.2, -0.1, 0, 0.2, -0.1, 0).finished();
  for (Index i = 4; i < 7; ++i)
    shifted.row(i) += (Eigen::Matrix<double, 1, 6>() << -0.3, 0.05, 0, -0.3, 0.05, 0).finished();
  const MatD z = model.encode(batch, Var<double>(x)).value();
  const MatD zs = model.encode(batch, Var<double>(shifted)).value();
  EXPECT_TRUE(zs.isApprox(z, 1e-10));
  Rng r0(1), r1(1);
  const MatD d = model.propose(Var<double>(z), x, false, r0).value();
  const MatD ds = model.propose(Var<double>(zs), shifted, false, r1).value();
  EXPECT_TRUE(ds.isApprox(d, 1e-10));
  const MatD g = model.goal_logits(Var<double>(z), x, Var<double>(d)).value();
  const MatD gs = model.goal_logits(Var<double>(zs), shifted, Var<double>(ds)).value();
  EXPECT_TRUE(gs.isApprox(g, 1e-10));
  // Without the scaling the paper's network sees absolute coordinates.
  nn::NerpModel<double> paper(test::small_config(), init);
  EXPECT_FALSE(paper.encode(batch, Var<double>(shifted))
                   .value()
                   .isApprox(paper.encode(batch, Var<double>(x)).value(), 1e-6));
}

// relative_delta: a δ head that outputs 0 proposes exactly the node's own p_T - p_t, and the
// goal net sees that move as residual 0 whatever the node's offset.
TEST(NerpModel, RelativeDeltaIsTheNodeOffsetPlusTheHeadsResidual) {
  Rng rng(13);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(scaled_relative_config(), init);
  for (const auto& p : model.named_parameters())
    if (p.name.rfind("delta.layers.4.", 0) == 0) p.var->mutable_value().setZero();
  const MatD v = random_features(rng, 3);
  const MatD z = MatD::Random(3, 8);
  Rng r(2);
  const MatD d = model.propose(Var<double>(z), v, true, r).value();
  EXPECT_TRUE(d.isApprox(v.rightCols(3) - v.leftCols(3), 1e-12));
  const MatD same = model.goal_logits(Var<double>(z), v, Var<double>(d)).value();
  MatD v2 = v;
  v2.rightCols(3).array() += 0.1;  // another target: the same residual 0 for its own offset
  const MatD d2 = v2.rightCols(3) - v2.leftCols(3);
  EXPECT_TRUE(model.goal_logits(Var<double>(z), v2, Var<double>(d2)).value().isApprox(same, 1e-12));
  EXPECT_FALSE(model.goal_logits(Var<double>(z), v2, Var<double>(d)).value().isApprox(same, 1e-6));
}

// Data-parallel training (docs/design.md §16): the shares of a batch, each with its BatchShare,
// have losses and gradients that sum to the whole batch's, with dropout on (each share draws the
// whole batch's masks), eq. 6's storage weights and extra goal rows; the mask stream ends where
// the whole batch's does.
void expect_shares_sum_to_the_batch(const nn::NerpNetConfig& config) {
  Rng rng(21);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(config, init);
  model.train();
  const std::vector<int> counts{4, 1, 2, 3, 2};
  const auto whole = nn::GraphBatch::build(counts);
  auto targets = random_targets(rng, counts);  // goal = 0, 1, 0, 1, 0
  targets.extra_graph = {1, 1, 3, 0};
  targets.extra_delta = MatD::Random(4, 3) * 0.1;
  targets.extra_goal = (MatD(4, 1) << 1, 0, 0, 1).finished();
  const MatD x = random_features(rng, whole.num_nodes());
  const auto params = model.named_parameters();
  const auto grads = [&] {
    std::vector<MatD> g;
    for (const auto& p : params) g.push_back(p.var->grad());
    return g;
  };
  for (const auto& p : params) p.var->zero_grad();
  Rng full_rng(5);
  const auto full = model.loss(whole, Var<double>(x), targets, full_rng);
  full.total.backward();
  const std::vector<MatD> want = grads();

  nn::BatchShare share;
  share.graphs_total = 5;
  share.delta_weight_total = 3 + 1 + 3 + 1 + 3;  // goal 0, 1, 0, 1, 0; storage weight 3
  share.goal_rows_total = 5 + 4;
  std::vector<MatD> sum;
  double total = 0;
  for (const auto& [first, last] : {std::pair{0, 2}, std::pair{2, 5}}) {
    const std::vector<int> part(counts.begin() + first, counts.begin() + last);
    const auto batch = nn::GraphBatch::build(part);
    nn::NerpTargets<double> t;
    t.delta = targets.delta.middleRows(first, last - first);
    t.goal = targets.goal.middleRows(first, last - first);
    t.selected.assign(targets.selected.begin() + first, targets.selected.begin() + last);
    std::vector<Index> extra;
    for (Index k = 0; k < 4; ++k)
      if (targets.extra_graph[k] >= first && targets.extra_graph[k] < last) extra.push_back(k);
    t.extra_delta.resize(static_cast<Index>(extra.size()), 3);
    t.extra_goal.resize(static_cast<Index>(extra.size()), 1);
    for (std::size_t k = 0; k < extra.size(); ++k) {
      t.extra_graph.push_back(targets.extra_graph[extra[k]] - first);
      t.extra_delta.row(static_cast<Index>(k)) = targets.extra_delta.row(extra[k]);
      t.extra_goal.row(static_cast<Index>(k)) = targets.extra_goal.row(extra[k]);
    }
    const Index node0 = whole.node_offset[first];
    share.graphs_before = first;
    for (const auto& p : params) p.var->zero_grad();
    Rng r(5);
    const auto loss =
        model.loss(batch, Var<double>(x.middleRows(node0, batch.num_nodes())), t, r, &share);
    loss.total.backward();
    total += loss.total.item();
    const std::vector<MatD> g = grads();
    if (sum.empty())
      sum = g;
    else
      for (std::size_t k = 0; k < g.size(); ++k) sum[k] += g[k];
    // The share's predictions are the whole batch's rows (the same dropout masks).
    EXPECT_LT((loss.delta_pred.value() - full.delta_pred.value().middleRows(first, last - first))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    EXPECT_TRUE(r == full_rng) << "share " << first << ": the mask stream ends elsewhere";
  }
  EXPECT_NEAR(total, full.total.item(), 1e-12);
  for (std::size_t k = 0; k < want.size(); ++k)
    test::expect_close(sum[k], want[k], 1e-9, 1e-12, params[k].name);
}

TEST(NerpModel, SharesOfABatchSumToTheBatchsLossAndGradients) {
  expect_shares_sum_to_the_batch(scaled_relative_config());
}

nn::NerpNetConfig best_of_config(int draws) {
  nn::NerpNetConfig c = scaled_relative_config();
  c.delta_best_of = draws;
  return c;
}

// K dropout draws per graph, each share drawing the whole batch's masks for its rows.
TEST(NerpModel, BestOfSharesSumToTheBatchsLossAndGradients) {
  expect_shares_sum_to_the_batch(best_of_config(3));
}

TEST(NerpModel, BestOfLossGradientsMatchFiniteDifferences) {
  expect_loss_gradients_match(best_of_config(4), 16, 79);
}

// Per row: (1 - ε) to the nearest draw, ε / (K - 1) to each other, values and gradients.
TEST(NerpModel, NearestOfWeighsTheSmallestErrorOfEachRow) {
  const double eps = nn::NerpNetConfig::kBestOfRelaxation;
  std::vector<Var<double>> draws{Var<double>((MatD(2, 1) << 0.3, 0.1).finished(), true),
                                 Var<double>((MatD(2, 1) << 0.2, 0.4).finished(), true),
                                 Var<double>((MatD(2, 1) << 0.5, 0.6).finished(), true)};
  const Var<double> y = nn::nearest_of(draws);
  EXPECT_NEAR(y.value()(0, 0), (1 - eps) * 0.2 + eps / 2 * (0.3 + 0.5), 1e-15);
  EXPECT_NEAR(y.value()(1, 0), (1 - eps) * 0.1 + eps / 2 * (0.4 + 0.6), 1e-15);
  ag::sum(y).backward();
  EXPECT_EQ(draws[0].grad(), (MatD(2, 1) << eps / 2, 1 - eps).finished());
  EXPECT_EQ(draws[1].grad(), (MatD(2, 1) << 1 - eps, eps / 2).finished());
  EXPECT_EQ(draws[2].grad(), (MatD(2, 1) << eps / 2, eps / 2).finished());
  const Var<double> one((MatD(2, 1) << 0.7, 0.8).finished());
  EXPECT_EQ(nn::nearest_of<double>({one}).value(), one.value());
  EXPECT_THROW(nn::nearest_of<double>({}), Error);
  EXPECT_THROW(nn::nearest_of<double>({one, Var<double>(MatD::Zero(3, 1))}), Error);
}

// Without dropout every draw is the same, and the relaxed weights sum to one: eq. 6 exactly.
// With it, the first draw is the one-draw loss's, and over a batch the nearest of 8 draws
// scores less than one draw (nearest_of's weights are tested above); out of training there is
// one draw.
TEST(NerpModel, BestOfScoresTheNearestDraw) {
  const std::vector<int> counts{3, 2, 4, 2, 3, 2};
  const auto batch = nn::GraphBatch::build(counts);
  Rng data(17);
  const auto targets = random_targets(data, counts);
  const Var<double> x(random_features(data, batch.num_nodes()));
  const auto delta_loss = [&](nn::NerpNetConfig c, int draws, bool training) {
    c.delta_best_of = draws;
    Rng init(18);
    nn::NerpModel<double> model(c, init);
    training ? model.train() : model.eval();
    Rng masks(19);
    return model.loss(batch, x, targets, masks);
  };
  nn::NerpNetConfig no_dropout = scaled_relative_config();
  no_dropout.delta_dropout = 0;
  EXPECT_NEAR(delta_loss(no_dropout, 4, true).delta.item(),
              delta_loss(no_dropout, 1, true).delta.item(), 1e-12);
  const auto one = delta_loss(scaled_relative_config(), 1, true);
  const auto eight = delta_loss(scaled_relative_config(), 8, true);
  EXPECT_TRUE(eight.delta_pred.value() == one.delta_pred.value());
  EXPECT_LT(eight.delta.item(), one.delta.item());
  EXPECT_EQ(delta_loss(scaled_relative_config(), 8, false).delta.item(),
            delta_loss(scaled_relative_config(), 1, false).delta.item());
}

TEST(NerpModel, BadTargetsAreRejected) {
  Rng rng(6);
  nn::NerpModel<double> model(test::small_config(), rng);
  const auto batch = nn::GraphBatch::build({3, 2});
  auto t = random_targets(rng, {3, 2});
  const Var<double> x(random_features(rng, 5));
  t.selected[1] = 2;  // graph 1 has two nodes
  EXPECT_THROW(model.loss(batch, x, t, rng), Error);
  EXPECT_THROW(model.encode(batch, Var<double>(random_features(rng, 4))), ShapeError);
}

TEST(Mlp, RejectsMalformedSpecs) {
  Rng rng(7);
  EXPECT_THROW(nn::Mlp<float>(nn::MlpSpec{{4}, {}, 0.0}, rng), Error);
  EXPECT_THROW(nn::Mlp<float>(nn::MlpSpec{{4, 3, 2}, {true, true}, 0.5}, rng), Error);
  EXPECT_THROW(nn::Mlp<float>(nn::MlpSpec{{4, 3, 2}, {true}, 1.0}, rng), Error);
}

nn::NerpNetConfig occupancy_config() {
  nn::NerpNetConfig c = scaled_relative_config();
  c.occupancy_features = true;
  return c;
}

// The occupancy columns: node 0's goal lies 3 cm from node 1 (x, y only), so node 1 sits 3 cm
// from a goal (node 2's is 5 cm away); a graph of one node has nothing near (the cap). In units
// of s = 0.1.
TEST(NerpModel, OccupancyColumnsAreDistancesToOtherNodesInUnitsOfS) {
  Rng init(5);
  nn::NerpModel<double> model(occupancy_config(), init);
  const auto batch = nn::GraphBatch::build({3, 1});
  MatD x(4, 6);
  x << 0.00, 0.00, 0.02, 0.30, 0.00, 0.02,  //
      0.30, 0.03, 0.50, -0.20, 0.0, 0.02,   //
      -0.3, -0.2, 0.02, 0.30, 0.08, 0.02,   //
      0.1, 0.1, 0.02, 0.1, 0.1, 0.02;
  const MatD in = model.encoder_input(batch, Var<double>(x)).value();
  ASSERT_EQ(in.cols(), 8);
  EXPECT_NEAR(in(0, 6), 0.03 / 0.1, 1e-12);  // node 0's goal to node 1 (z ignored)
  EXPECT_NEAR(in(1, 7), 0.03 / 0.1, 1e-12);  // node 1 to node 0's goal, the nearer one
  EXPECT_NEAR(in(2, 7), std::hypot(0.1, 0.2) / 0.1, 1e-12);  // node 2 to node 1's goal
  EXPECT_NEAR(in(3, 6), nn::NerpNetConfig::kOccupancyCap / 0.1, 1e-12);
  EXPECT_NEAR(in(3, 7), nn::NerpNetConfig::kOccupancyCap / 0.1, 1e-12);
  // The first six columns are the scaled, scene-centred features, as without occupancy.
  Rng init2(5);
  nn::NerpModel<double> plain(scaled_relative_config(), init2);
  EXPECT_TRUE(in.leftCols(6).isApprox(plain.encoder_input(batch, Var<double>(x)).value(), 1e-12));
}

TEST(NerpModel, OccupancyLossGradientsMatchFiniteDifferences) {
  expect_loss_gradients_match(occupancy_config(), 14, 78);
}

nn::NerpNetConfig size_config() {
  nn::NerpNetConfig c = occupancy_config();
  c.size_features = true;
  return c;
}

// The seventh column, each node's footprint radius, reaches the encoder in units of s beside the
// scene-centred V and the occupancy columns (computed from V alone), and changes what the nets
// output; x without it is refused with the key that asks for it.
TEST(NerpModel, SizeColumnIsTheRadiusInUnitsOfSAndChangesTheOutput) {
  Rng rng(15);
  Rng init = rng.split("init"), init2 = rng.split("init");
  nn::NerpModel<double> sized(size_config(), init);
  nn::NerpModel<double> plain(occupancy_config(), init2);
  const auto batch = nn::GraphBatch::build({3, 2});
  const MatD v = random_features(rng, 5);
  MatD x(5, 7);
  x << v, MatD::Constant(5, 1, 0.03);
  x(1, 6) = 0.05;
  const MatD in = sized.encoder_input(batch, Var<double>(x)).value();
  ASSERT_EQ(in.cols(), 9);
  const MatD ref = plain.encoder_input(batch, Var<double>(v)).value();  // (5, 8)
  EXPECT_TRUE(in.leftCols(6).isApprox(ref.leftCols(6), 1e-12));
  EXPECT_TRUE(in.rightCols(2).isApprox(ref.rightCols(2), 1e-12));
  EXPECT_NEAR(in(0, 6), 0.03 / 0.1, 1e-12);
  EXPECT_NEAR(in(1, 6), 0.05 / 0.1, 1e-12);
  MatD bigger = x;
  bigger(0, 6) = 0.08;
  EXPECT_FALSE(sized.encode(batch, Var<double>(bigger))
                   .value()
                   .isApprox(sized.encode(batch, Var<double>(x)).value(), 1e-6));
  try {
    sized.encode(batch, Var<double>(v));
    ADD_FAILURE() << "a 6-column x was accepted";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("model.size_features"), std::string::npos) << e.what();
  }
}

TEST(NerpModel, SizeLossGradientsMatchFiniteDifferences) {
  expect_loss_gradients_match(size_config(), 16, 79);
}

}  // namespace
}  // namespace nerp
