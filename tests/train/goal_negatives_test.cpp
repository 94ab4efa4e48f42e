// Extra goal-net negatives (data.goal_negatives): sampling and labels, the changed loss (eq. 8
// over the expert's and the extra rows; gradient-checked in double), config keys, and the
// trainer drawing them deterministically.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "autograd/gradcheck.h"
#include "core/config.h"
#include "core/error.h"
#include "train/collate.h"
#include "train/core_train_config.h"
#include "train/core_trainer.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;
using ag::Var;

nn::NerpNetConfig tiny() {
  nn::NerpNetConfig c;
  c.hidden = 8;
  c.selector_hidden = {8, 6};
  c.delta_hidden = {8, 7, 6, 5};
  c.goal_hidden = {8, 6};
  return c;
}

// Graphs of `counts` nodes; graph g is a goal move when g is even.
nn::NerpTargets<double> targets(Rng& rng, const std::vector<int>& counts) {
  nn::NerpTargets<double> t;
  const Index g = static_cast<Index>(counts.size());
  t.delta.resize(g, 3);
  t.goal.resize(g, 1);
  for (Index i = 0; i < g; ++i) {
    t.selected.push_back(static_cast<std::int32_t>(rng.below(counts[i])));
    for (int c = 0; c < 3; ++c) t.delta(i, c) = rng.uniform(-0.3, 0.3);
    t.goal(i, 0) = i % 2 == 0 ? 1.0 : 0.0;
  }
  return t;
}

// Extra rows for graphs 0 and 2 with mixed labels.
void add_extras(nn::NerpTargets<double>& t) {
  t.extra_graph = {0, 0, 2};
  t.extra_delta.resize(3, 3);
  t.extra_delta << 0.1, -0.2, 0.0, 0.05, 0.0, 0.01, -0.3, 0.2, 0.0;
  t.extra_goal.resize(3, 1);
  t.extra_goal << 1, 0, 0;
}

MatD features(Rng& rng, Index n) {
  MatD x(n, 6);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = rng.uniform(-0.5, 0.5);
  return x;
}

TEST(GoalNegatives, LossWithExtraRowsMatchesFiniteDifferences) {
  Rng rng(11);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(tiny(), init);
  model.train();
  const std::vector<int> counts{3, 2, 4};
  const auto batch = nn::GraphBatch::build(counts);
  auto t = targets(rng, counts);
  add_extras(t);
  std::vector<Var<double>> inputs;
  for (const auto& p : model.named_parameters()) inputs.push_back(*p.var);
  inputs.push_back(Var<double>(features(rng, batch.num_nodes()), true));
  auto f = [&](std::vector<Var<double>>& v) {
    Rng mask(5);
    return model.loss(batch, v.back(), t, mask).total;
  };
  const auto res = ag::gradcheck(f, inputs, 1e-6, 1e-5, 1e-8);
  EXPECT_TRUE(res.ok) << res.report;
}

TEST(GoalNegatives, GoalLossIsTheMeanOverAllGoalRows) {
  Rng rng(12);
  Rng init = rng.split("init");
  nn::NerpModel<double> model(tiny(), init);
  model.eval();
  const std::vector<int> counts{3, 2, 4};
  const auto batch = nn::GraphBatch::build(counts);
  const Var<double> x(features(rng, batch.num_nodes()));
  const auto plain = targets(rng, counts);
  auto extra = plain;
  add_extras(extra);
  Rng r0(1), r1(1);
  const auto a = model.loss(batch, x, plain, r0);
  const auto b = model.loss(batch, x, extra, r1);
  // The other heads and the expert rows' logits are untouched.
  EXPECT_EQ(a.selector.item(), b.selector.item());
  EXPECT_EQ(a.delta.item(), b.delta.item());
  EXPECT_TRUE(a.goal_logits.value().isApprox(b.goal_logits.value(), 1e-12));
  // Extra rows' BCE by hand from r_Ψ(z of their graph's selected node, δ).
  const Var<double> z = model.encode(batch, x);
  std::vector<std::int32_t> rows;
  for (std::int32_t g : extra.extra_graph) rows.push_back(batch.node_offset[g] + plain.selected[g]);
  MatD v(static_cast<Index>(rows.size()), 6);  // V of each extra row's node
  for (std::size_t k = 0; k < rows.size(); ++k)
    v.row(static_cast<Index>(k)) = x.value().row(rows[k]);
  const MatD logits =
      model.goal_logits(ag::gather_rows(z, rows), v, Var<double>(extra.extra_delta)).value();
  double extra_sum = 0;
  for (Index k = 0; k < logits.rows(); ++k) {
    const double p = 1 / (1 + std::exp(-logits(k, 0))), y = extra.extra_goal(k, 0);
    extra_sum += -(y * std::log(p) + (1 - y) * std::log(1 - p));
  }
  EXPECT_NEAR(b.goal.item(), (3 * a.goal.item() + extra_sum) / 6, 1e-10);
  // Malformed extras are named.
  auto bad = extra;
  bad.extra_graph[1] = 3;
  Rng r2(1);
  EXPECT_THROW(model.loss(batch, x, bad, r2), Error);
  bad = extra;
  bad.extra_goal.resize(2, 1);
  EXPECT_THROW(model.loss(batch, x, bad, r2), ShapeError);
}

train::CoreSample sample(int nodes, float goal, Vec3 delta) {
  train::CoreSample s;
  s.nodes = Mat::Zero(nodes, 6);
  s.selected = nodes - 1;
  s.delta = delta;
  s.goal = goal;
  return s;
}

TEST(GoalNegatives, PerturbsOnlyGoalMovesAndLabelsByDistance) {
  const auto s0 = sample(2, 1, Vec3(0.1f, 0.2f, 0.01f)), s1 = sample(3, 0, Vec3(0.3f, 0, 0)),
             s2 = sample(1, 1, Vec3(-0.2f, 0.1f, 0));
  train::CoreBatch b = train::collate({&s0, &s1, &s2});
  train::GoalNegativeOptions o;
  o.count = 200;
  o.scale = 0.01;
  o.positive_radius = 0.01;
  Rng rng(3);
  train::add_goal_negatives(b, o, rng);
  const auto& t = b.targets;
  ASSERT_EQ(t.extra_graph.size(), 400u);  // graphs 0 and 2, not the storage move
  int positives = 0;
  for (std::size_t k = 0; k < t.extra_graph.size(); ++k) {
    const int g = t.extra_graph[k];
    EXPECT_EQ(g, k < 200 ? 0 : 2);
    const Vec3 eps = (t.extra_delta.row(static_cast<Index>(k)) - t.delta.row(g)).transpose();
    EXPECT_FLOAT_EQ(eps.z(), 0.0f);
    EXPECT_EQ(t.extra_goal(static_cast<Index>(k), 0), eps.norm() <= 0.01f + 1e-6f ? 1.0f : 0.0f);
    positives += t.extra_goal(static_cast<Index>(k), 0) > 0 ? 1 : 0;
  }
  // ||ε|| <= σ has probability 1 - e^{-1/2} = 0.39 in 2-D.
  EXPECT_NEAR(positives / 400.0, 0.39, 0.08);
  // Same stream, same rows; count 0 adds none.
  train::CoreBatch again = train::collate({&s0, &s1, &s2});
  Rng rng2(3);
  train::add_goal_negatives(again, o, rng2);
  EXPECT_EQ(again.targets.extra_delta, t.extra_delta);
  o.count = 0;
  train::add_goal_negatives(again, o, rng2);
  EXPECT_TRUE(again.targets.extra_graph.empty());
  o.scale = 0;
  EXPECT_THROW(train::add_goal_negatives(again, o, rng2), Error);
}

TEST(GoalNegatives, ConfigKeysDefaultOffAndAreChecked) {
  Config none = Config::parse("data: {val_fraction: 0.1}\n", "none.yaml");
  EXPECT_EQ(train::CoreTrainConfig::from(none).goal_negatives.count, 0);
  Config on = Config::parse(
      "data: {goal_negatives: 4, goal_negative_scale: 0.05, goal_positive_radius: 0.02}\n",
      "on.yaml");
  const auto c = train::CoreTrainConfig::from(on);
  on.check_unknown_keys();
  EXPECT_EQ(c.goal_negatives.count, 4);
  EXPECT_DOUBLE_EQ(c.goal_negatives.scale, 0.05);
  EXPECT_DOUBLE_EQ(c.goal_negatives.positive_radius, 0.02);
  Config bad = Config::parse("data: {goal_negatives: -1}\n", "bad.yaml");
  try {
    train::CoreTrainConfig::from(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: data.goal_negatives"), std::string::npos)
        << e.what();
  }
}

// The loss columns of metrics.csv (graphs/s is timing).
std::string losses(const fs::path& run) {
  std::ifstream in(run / "metrics.csv");
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(GoalNegatives, TrainerDrawsThemDeterministically) {
  Rng rng(4);
  std::vector<train::CoreSample> data;
  for (int p = 0; p < 48; ++p) {
    auto s = sample(3, p % 2 ? 1.0f : 0.0f, Vec3(rng.uniformf() - 0.5f, rng.uniformf() - 0.5f, 0));
    for (Index i = 0; i < s.nodes.size(); ++i) s.nodes.data()[i] = rng.uniformf() - 0.5f;
    s.problem = p;
    data.push_back(s);
  }
  train::CoreTrainConfig c;
  c.model = tiny();
  c.batch = 16;
  c.epochs = 2;
  c.threads = 1;
  c.log_every = 1;
  c.val_every = 100;
  const fs::path base =
      fs::temp_directory_path() / ("nerp-goal-negatives-test-" + std::to_string(::getpid()));
  fs::remove_all(base);
  auto run = [&](const std::string& name, int count) {
    auto cfg = c;
    cfg.goal_negatives.count = count;
    train::train_core(cfg, "", data, {}, (base / name).string(), false, false);
    return losses(base / name);
  };
  const std::string off = run("off", 0), a = run("a", 3), b = run("b", 3);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, off);
  fs::remove_all(base);
}

}  // namespace
}  // namespace nerp
