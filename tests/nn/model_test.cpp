// The NeRP core model: gradients of the joint loss, permutation equivariance, batching.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "nn/mlp.h"
#include "nn_test_util.h"

namespace nerp {
namespace {

using ag::Var;

MatD random_features(Rng& rng, Index n) {
  MatD x(n, 6);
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
  const MatD stochastic = model.propose(replicas, true, drop).value();
  const MatD deterministic = model.propose(replicas, false, drop).value();
  EXPECT_FALSE(stochastic.row(0).isApprox(stochastic.row(1)));
  for (int b = 1; b < 6; ++b) EXPECT_TRUE(deterministic.row(b) == deterministic.row(0));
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

}  // namespace
}  // namespace nerp
