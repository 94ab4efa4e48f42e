#include "plan/nerp_planner.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "nn/state_dict.h"
#include "plan/placement.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

using test::hand_made;
using test::ScriptedModel;

// Carries a decision out on the hand-made scene: the node's cloud and p_t move by δ.
void apply(Perceived& p, const Decision& d) {
  p.clouds[static_cast<std::size_t>(d.node)].rowwise() += d.delta.transpose();
  p.graph.nodes.block<1, 3>(d.node, 0) += d.delta.transpose();
}

// Smallest distance between node `i`'s cloud moved by δ and any other node's cloud.
float clearance(const Perceived& p, int i, const Vec3& delta) {
  float best = 1e9f;
  const Mat moved = p.clouds[static_cast<std::size_t>(i)].rowwise() + delta.transpose();
  for (int j = 0; j < p.num_nodes(); ++j) {
    if (j == i) continue;
    for (Index k = 0; k < moved.rows(); ++k)
      best = std::min(best, (p.clouds[static_cast<std::size_t>(j)].rowwise() - moved.row(k))
                                .rowwise()
                                .norm()
                                .minCoeff());
  }
  return best;
}

PlannerConfig swap_config() {
  PlannerConfig c;
  c.n_rollouts = 8;
  c.num_proposals = 16;
  c.collision_margin = 0.02;
  return c;
}

DecisionContext context(const Perceived& p, const sim::TableSpec& table, int horizon) {
  DecisionContext ctx;
  ctx.perceived = &p;
  ctx.table = &table;
  ctx.horizon_left = horizon;
  return ctx;
}

TEST(NerpPlanner, SolvesATwoObjectSwap) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  for (const CollisionCheck mode : {CollisionCheck::kAll, CollisionCheck::kBestFirst}) {
    Perceived p = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}});
    const Perceived start = p;
    ScriptedModel model;
    test::GeometricCollision collision(0.01f);
    PlannerConfig cfg = swap_config();
    cfg.collision_check = mode;
    NerpPlanner planner(cfg, model, &collision);
    Rng rng(5);
    std::vector<Decision> done;
    int h = 4;
    for (int guard = 0; guard < 6; ++guard) {
      const Decision d = planner.decide(context(p, table, h), rng);
      if (d.stop) break;
      ASSERT_GE(d.node, 0) << d.reason;
      // Never a colliding or off-table placement, whatever the scores said.
      EXPECT_GE(clearance(p, d.node, d.delta), 0.01f) << "step " << done.size();
      apply(p, d);
      done.push_back(d);
      h -= 1;
    }
    ASSERT_EQ(done.size(), 3u) << "expected storage, goal, goal";
    EXPECT_FALSE(done[0].to_goal);  // both goals are blocked: the first move must be storage
    EXPECT_TRUE(done[1].to_goal);
    EXPECT_TRUE(done[2].to_goal);
    EXPECT_NE(done[1].node, done[0].node);  // the other object goes to its (now free) goal
    EXPECT_EQ(done[2].node, done[0].node);  // then the stored one
    EXPECT_LT(p.error(), 1e-5);
    // The executed first step came from a rollout that solved it in 3 steps.
    EXPECT_EQ(done[0].rollout_steps, 3);
    EXPECT_LT(done[0].rollout_error, 1e-5);
    // At step 0 both goals were occupied: every accepted proposal is a collision-free storage
    // spot (goal score < 0.5), every goal move was rejected.
    int accepted = 0;
    for (std::size_t b = 0; b < done[0].rejected.size(); ++b) {
      if (done[0].rejected[b]) continue;
      ++accepted;
      EXPECT_LT(done[0].proposal_scores(static_cast<Index>(b)), 0.5f);
      EXPECT_GE(
          clearance(start, done[0].node, done[0].proposals.row(static_cast<Index>(b)).transpose()),
          0.01f);
    }
    EXPECT_GT(accepted, 0);
  }
}

TEST(NerpPlanner, CollidingProposalsAreNeverExecuted) {
  // One object next to another; every proposal except a few lands on the neighbour and scores
  // best. With the collision net the planner picks a free one; without it, a colliding one.
  class Greedy : public ScriptedModel {
   public:
    Mat propose(const Mat& z, const Mat&, bool, Rng&) const override {
      Mat d(z.rows(), 3);
      for (Index b = 0; b < z.rows(); ++b)
        d.row(b) << (b % 4 == 3 ? -0.15f : 0.1f + 0.002f * (b % 8)), 0.0f, 0.0f;  // +x: onto node 1
      return d;
    }
    Mat goal_logits(const Mat& z, const Mat&, const Mat& delta) const override {
      Mat out(z.rows(), 1);
      for (Index b = 0; b < z.rows(); ++b) out(b, 0) = delta(b, 0) > 0 ? 5.0f : -5.0f;
      return out;
    }
    Mat selector_logits(const Mat& z) const override {
      Mat out(z.rows(), 1);
      for (Index i = 0; i < z.rows(); ++i) out(i, 0) = i % 2 == 0 ? 20.0f : -20.0f;  // node 0
      return out;
    }
  };
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{-0.05f, 0, 0}, {0.05f, 0, 0}}, {{0.3f, 0.2f, 0}, {0.05f, 0, 0}});
  Greedy model;
  test::GeometricCollision collision(0.01f);
  for (const CollisionCheck mode : {CollisionCheck::kAll, CollisionCheck::kBestFirst}) {
    PlannerConfig cfg;
    cfg.n_rollouts = 3;
    cfg.num_proposals = 8;
    cfg.collision_check = mode;
    NerpPlanner planner(cfg, model, &collision);
    Rng rng(1);
    const Decision d = planner.decide(context(p, table, 1), rng);
    ASSERT_EQ(d.node, 0);
    EXPECT_GE(clearance(p, 0, d.delta), 0.01f);
    EXPECT_FLOAT_EQ(d.delta.x(), -0.15f);
    for (Index b = 0; b < d.proposals.rows(); ++b) {
      const bool free = clearance(p, 0, d.proposals.row(b).transpose()) >= 0.01f;
      EXPECT_EQ(d.rejected[static_cast<std::size_t>(b)], free ? 0 : 1) << "proposal " << b;
      EXPECT_EQ(d.proposal_scores(b) < 0, !free);
    }
  }
  PlannerConfig none;
  none.n_rollouts = 3;
  none.num_proposals = 8;
  none.collision = CollisionMode::kNone;
  NerpPlanner blind(none, model, nullptr);
  Rng rng(1);
  const Decision d = blind.decide(context(p, table, 1), rng);
  EXPECT_GT(d.delta.x(), 0.0f);  // shows the test above can fail: it lands on node 1
  EXPECT_LT(clearance(p, 0, d.delta), 0.01f);
}

TEST(NerpPlanner, UnmatchedSegmentsBlockPlacements) {
  // Node 0's goal is taken by an object seen now but not in the target view (no node for it).
  const sim::TableSpec table{0.8, 0.6, 0.04};
  Perceived p = hand_made({{-0.1f, 0, 0}}, {{0.1f, 0, 0}});
  graph::Segment hidden;
  hidden.points = test::disc_cloud(0.1f, 0.0f);
  p.current_segments.resize(2);
  p.current_segments[1] = hidden;
  p.alignment.unmatched_current = {1};
  ScriptedModel model;
  test::GeometricCollision collision(0.01f);
  PlannerConfig cfg = swap_config();
  NerpPlanner planner(cfg, model, &collision);
  Rng rng(4);
  const Decision d = planner.decide(context(p, table, 2), rng);
  ASSERT_EQ(d.node, 0) << d.reason;
  const Mat moved = p.clouds[0].rowwise() + d.delta.transpose();
  float gap = 1e9f;
  for (Index k = 0; k < moved.rows(); ++k)
    gap = std::min(gap, (hidden.points.rowwise() - moved.row(k)).rowwise().norm().minCoeff());
  EXPECT_GE(gap, 0.01f);
  EXPECT_FALSE(d.to_goal);
  // Without the obstacle the goal move is taken: the check above can fail.
  p.alignment.unmatched_current.clear();
  Rng rng2(4);
  EXPECT_TRUE(planner.decide(context(p, table, 2), rng2).to_goal);
}

TEST(NerpPlanner, BestFirstScoresFewerPairsThanAll) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}, {0, 0.15f, 0}},
                                {{0.1f, 0, 0}, {-0.1f, 0, 0}, {0, -0.15f, 0}});
  ScriptedModel model;
  std::vector<Decision> d;
  std::vector<std::int64_t> pairs;
  for (const CollisionCheck mode : {CollisionCheck::kAll, CollisionCheck::kBestFirst}) {
    test::GeometricCollision collision(0.01f);
    PlannerConfig cfg = swap_config();
    cfg.collision_check = mode;
    NerpPlanner planner(cfg, model, &collision);
    Rng rng(11);
    d.push_back(planner.decide(context(p, table, 6), rng));
    pairs.push_back(planner.collision_stats().net_pairs);
  }
  // Same random draws, same choice; the rejected flags of the executed step agree too.
  EXPECT_EQ(d[0].node, d[1].node);
  EXPECT_TRUE(d[0].delta.isApprox(d[1].delta));
  EXPECT_EQ(d[0].rejected, d[1].rejected);
  EXPECT_LT(pairs[1], pairs[0]);
}

TEST(NerpPlanner, ExecutesTheFirstStepOfTheLeastErrorRollout) {
  // One node and random proposals of equal score: with a one-step horizon each rollout's pick is
  // the first proposal of its own B, and the executed one must be the closest to the goal.
  class Random : public ScriptedModel {
   public:
    Mat propose(const Mat& z, const Mat&, bool, Rng& rng) const override {
      Mat d(z.rows(), 3);
      for (Index b = 0; b < z.rows(); ++b)
        d.row(b) << static_cast<float>(rng.uniform(-0.2, 0.2)),
            static_cast<float>(rng.uniform(-0.2, 0.2)), 0.0f;
      last_proposals = d;
      return d;
    }
    Mat goal_logits(const Mat& z, const Mat&, const Mat&) const override {
      return Mat::Zero(z.rows(), 1);
    }
  };
  const sim::TableSpec table{2.0, 2.0, 0.04};
  const Perceived p = hand_made({{0, 0, 0}}, {{0.1f, 0.05f, 0}});
  Random model;
  PlannerConfig cfg;
  cfg.n_rollouts = 6;
  cfg.num_proposals = 4;
  cfg.collision = CollisionMode::kNone;
  NerpPlanner planner(cfg, model, nullptr);
  Rng rng(3);
  const Decision d = planner.decide(context(p, table, 1), rng);
  const Vec3 now = p.graph.nodes.block<1, 3>(0, 0).transpose(),
             goal = p.graph.nodes.block<1, 3>(0, 3).transpose();
  double best = 1e9;
  int best_r = -1;
  for (int r = 0; r < cfg.n_rollouts; ++r) {
    const Vec3 delta = model.last_proposals.row(r * cfg.num_proposals).transpose();
    const double e = (now + delta - goal).norm();
    if (e < best) best = e, best_r = r;
  }
  EXPECT_TRUE(d.delta.isApprox(model.last_proposals.row(best_r * cfg.num_proposals).transpose()));
  EXPECT_NEAR(d.rollout_error, best, 1e-6);
  EXPECT_EQ(d.rollouts, cfg.n_rollouts);
  EXPECT_EQ(d.rollout_steps, 1);
  EXPECT_TRUE(d.proposals.isApprox(
      model.last_proposals.middleRows(best_r * cfg.num_proposals, cfg.num_proposals)));
}

TEST(NerpPlanner, StopsWhenEveryNodeIsWithinTolerance) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  ScriptedModel model;
  PlannerConfig cfg;
  cfg.collision = CollisionMode::kNone;
  NerpPlanner planner(cfg, model, nullptr);
  Rng rng(0);
  const Perceived near = hand_made({{0, 0, 0}, {0.2f, 0, 0}}, {{0.002f, 0, 0}, {0.2f, 0.001f, 0}});
  const Decision stop = planner.decide(context(near, table, 4), rng);
  EXPECT_TRUE(stop.stop);
  EXPECT_EQ(model.encode_calls, 0);  // no planning at all
  const Perceived far = hand_made({{0, 0, 0}, {0.2f, 0, 0}}, {{0.004f, 0, 0}, {0.2f, 0, 0}});
  const Decision go = planner.decide(context(far, table, 4), rng);
  EXPECT_FALSE(go.stop);
  EXPECT_EQ(go.node, 0);
  EXPECT_EQ(planner.decide(context(Perceived{}, table, 4), rng).stop, true);
  // A height difference between the views (an object segmented differently in each) is no
  // error a planar move could remove: 1 mm off in the plane and 5 mm in z is at the goal.
  Perceived higher = hand_made({{0, 0, 0}, {0.2f, 0, 0}}, {{0.001f, 0, 0}, {0.2f, 0, 0}});
  higher.graph.nodes(0, 5) += 0.005f;
  higher.graph.nodes(1, 5) -= 0.004f;
  EXPECT_TRUE(planner.decide(context(higher, table, 4), rng).stop);
  EXPECT_EQ(model.encode_calls, 1);  // only the far scene above was planned
}

TEST(NerpPlanner, ReportsWhenEveryProposalIsRejected) {
  // Every proposal leaves the table.
  class OffTable : public ScriptedModel {
   public:
    Mat propose(const Mat& z, const Mat&, bool, Rng&) const override {
      proposals_made += static_cast<int>(z.rows());
      return Mat::Constant(z.rows(), 3, 2.0f);
    }
    mutable int proposals_made = 0;
  };
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{0, 0, 0}}, {{0.2f, 0, 0}});
  OffTable model;
  PlannerConfig cfg;
  cfg.n_rollouts = 2;
  cfg.num_proposals = 4;
  cfg.resample_tries = 3;
  cfg.collision = CollisionMode::kNone;
  NerpPlanner planner(cfg, model, nullptr);
  Rng rng(0);
  const Decision d = planner.decide(context(p, table, 2), rng);
  EXPECT_FALSE(d.stop);
  EXPECT_EQ(d.node, -1);
  EXPECT_NE(d.reason.find("rejected"), std::string::npos) << d.reason;
  EXPECT_EQ(model.proposals_made, 2 * 4 * 3);  // every rollout, every try
  for (auto r : d.rejected) EXPECT_EQ(r, 1);
}

TEST(NerpPlanner, TooManyNodesIsAClearError) {
  const sim::TableSpec table{10, 10, 0.04};
  std::vector<Vec3> now, goal;
  for (int i = 0; i <= nn::GraphBatch::kMaxObjects; ++i) {
    now.emplace_back(0.1f * (i % 9) - 0.4f, 0.1f * (i / 9) - 0.4f, 0.0f);
    goal.emplace_back(now.back() + Vec3(0.01f, 0, 0));
  }
  ScriptedModel model;
  PlannerConfig cfg;
  cfg.collision = CollisionMode::kNone;
  NerpPlanner planner(cfg, model, nullptr);
  Rng rng(0);
  try {
    planner.decide(context(hand_made(now, goal), table, 2), rng);
    FAIL() << "accepted " << now.size() << " nodes";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 64"), std::string::npos) << e.what();
  }
}

TEST(NerpPlanner, DeterministicGivenTheRng) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}});
  ScriptedModel model;
  test::GeometricCollision collision;
  NerpPlanner planner(swap_config(), model, &collision);
  Rng a(9), b(9), c(10);
  const Decision x = planner.decide(context(p, table, 4), a);
  const Decision y = planner.decide(context(p, table, 4), b);
  const Decision z = planner.decide(context(p, table, 4), c);
  EXPECT_TRUE(x.proposals.isApprox(y.proposals));
  EXPECT_TRUE(x.delta.isApprox(y.delta));
  EXPECT_FALSE(x.proposals.isApprox(z.proposals));
}

TEST(NerpPlanner, PlacementPointsAreTheNearestAcceptedPlacements) {
  Mat cand(5, 3);
  cand << 0, 0, 0, 0.01f, 0, 0, 0.2f, 0, 0, 0, 0.03f, 0, 0.02f, 0.0f, 0;
  const PlacementMap m = placement_map(Vec3(0.0f, 0, 0), cand, 3, 0.05);
  ASSERT_EQ(m.points.rows(), 3);
  EXPECT_FLOAT_EQ(m.cost(0), 0.0f);
  EXPECT_FLOAT_EQ(m.cost(1), 0.01f);
  EXPECT_FLOAT_EQ(m.cost(2), 0.02f);
  EXPECT_EQ(placement_map(Vec3(0.0f, 0, 0), cand, 10, 0.05).points.rows(), 4);  // 0.2 is out
  // The planner fills them from its accepted proposals: all within the radius of p_best.
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}});
  ScriptedModel model;
  test::GeometricCollision collision;
  PlannerConfig cfg = swap_config();
  cfg.placement_radius = 0.5;
  NerpPlanner planner(cfg, model, &collision);
  Rng rng(2);
  const Decision d = planner.decide(context(p, table, 4), rng);
  ASSERT_GE(d.placement_points.rows(), 1);
  const Vec3 best = p.graph.nodes.block<1, 3>(d.node, 0).transpose() + d.delta;
  EXPECT_TRUE(d.placement_points.row(0).transpose().isApprox(best));
  for (Index m2 = 0; m2 < d.placement_points.rows(); ++m2)
    EXPECT_NEAR(d.placement_cost(m2), (d.placement_points.row(m2).transpose() - best).norm(), 1e-6);
}

// A NeRP core model small enough for unit tests (hidden 16), the paper's structure otherwise.
nn::NerpNetConfig tiny_net_config() {
  nn::NerpNetConfig nc;
  nc.hidden = 16;
  nc.selector_hidden = {16, 8};
  nc.delta_hidden = {16, 16, 8, 8};
  nc.goal_hidden = {16, 8};
  return nc;
}

TEST(NerpPlanner, RealNetworksRunEndToEnd) {
  // A tiny randomly initialised NeRP and collision net: shapes, timing and the contract.
  nn::NerpNetConfig nc = tiny_net_config();
  Rng init(0);
  nn::NerpModel<float> net(nc, init);
  net.eval();
  nn::CollisionNetConfig cc;
  cc.sa1_hidden = {8, 8};
  cc.sa2_hidden = {8};
  cc.global_hidden = {16};
  cc.head_hidden = {8};
  nn::CollisionNet<float> cnet(cc, init);
  NerpModelAdapter model(net);
  CollisionNetPairModel collision(cnet, 64);
  PlannerConfig cfg;
  cfg.n_rollouts = 3;
  cfg.num_proposals = 5;
  cfg.collision_margin = 0.5;  // every pair reaches the net
  NerpPlanner planner(cfg, model, &collision);
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}},
                                {{0.1f, 0, 0}, {-0.1f, 0, 0}, {0, -0.1f, 0}});
  Rng rng(4);
  const Decision d = planner.decide(context(p, table, 6), rng);
  EXPECT_EQ(d.proposals.rows(), 5);
  EXPECT_EQ(d.rejected.size(), 5u);
  EXPECT_EQ(d.proposal_scores.size(), 5);
  EXPECT_GT(d.timing.total, 0);
  EXPECT_GT(d.timing.encoder, 0);
  // GEMM work per stage (bench plan's arithmetic limit): every network stage did some.
  EXPECT_GT(d.timing.encoder_gflop, 0);
  EXPECT_GT(d.timing.proposals_gflop, 0);
  EXPECT_GT(d.timing.collision_gflop, 0);
  EXPECT_GT(d.timing.goal_gflop, 0);
  EXPECT_GT(planner.collision_stats().net_pairs, 0);
  // Dropout on: the B replicas of z_i give different proposals.
  EXPECT_FALSE(d.proposals.row(0).isApprox(d.proposals.row(1)));
  PlannerConfig det = cfg;
  det.proposals = ProposalMode::kDeterministic;
  NerpPlanner ablation(det, model, &collision);
  const Decision e = ablation.decide(context(p, table, 6), rng);
  for (Index b = 1; b < e.proposals.rows(); ++b)
    EXPECT_TRUE(e.proposals.row(b).isApprox(e.proposals.row(0)));
  EXPECT_EQ(ablation.name(), "nerp[proposals=deterministic]");
}

// A model that reads footprint radii gets, in every stacked graph, the perceived graph's radii
// as its seventh column; without them the adapter refuses with the key that asks for them.
TEST(ModelBundle, TheAdapterGivesASizedModelTheRadiiOfEveryGraph) {
  nn::NerpNetConfig nc = tiny_net_config();
  nc.size_features = true;
  Rng init(8);
  nn::NerpModel<float> net(nc, init);
  net.eval();
  Mat nodes(4, 6);  // two graphs of two nodes
  nodes << -0.1f, 0, 0.02f, 0.1f, 0, 0.02f, 0.1f, 0, 0.02f, -0.1f, 0, 0.02f,  //
      0, 0.1f, 0.02f, 0.1f, 0, 0.02f, 0.1f, 0, 0.02f, -0.1f, 0, 0.02f;
  Mat x(4, 7);
  x << nodes, (Mat(4, 1) << 0.03f, 0.05f, 0.03f, 0.05f).finished();
  const ag::NoGradGuard no_grad;
  const Mat direct =
      net.encode(nn::GraphBatch::build({2, 2}), ag::Var<float>(x)).value();  // (4, 16)
  const NerpModelAdapter adapter(net);
  EXPECT_TRUE(adapter.encode(nodes, 2, {0.03f, 0.05f}).isApprox(direct, 1e-6f));
  EXPECT_FALSE(adapter.encode(nodes, 2, {0.05f, 0.03f}).isApprox(direct, 1e-4f));
  try {
    adapter.encode(nodes, 2, {});
    FAIL() << "a sized model was encoded without radii";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("size_features"), std::string::npos) << e.what();
  }
}

TEST(ModelBundle, LoadsRunFoldersF16TooAndNamesBadTensors) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("nerp_plan_bundle_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "f32");
  fs::create_directories(dir / "f16");
  fs::create_directories(dir / "wrong");
  const std::string yaml =
      "model:\n  hidden: 16\n  selector_hidden: [16, 8]\n  delta_hidden: [16, 16, 8, 8]\n"
      "  goal_hidden: [16, 8]\n  delta_dropout: 0.5\ntrain: {seed: 0}\ndata: {path: x}\n";
  nn::NerpNetConfig nc = tiny_net_config();
  Rng init(7);
  nn::NerpModel<float> net(nc, init);
  for (const char* sub : {"f32", "f16", "wrong"})
    atomic_write((dir / sub / "config.yaml").string(), yaml);
  nn::save_weights(net, (dir / "f32" / "model.safetensors").string());
  nn::save_weights(net, (dir / "f16" / "model.safetensors").string(), safetensors::DType::F16);
  nc.hidden = 24;
  nn::NerpModel<float> other(nc, init);
  nn::save_weights(other, (dir / "wrong" / "model.safetensors").string());

  const LoadedCoreModel a = load_core_model((dir / "f32").string());
  const LoadedCoreModel b = load_core_model((dir / "f16").string());
  EXPECT_FALSE(a.model->is_training());
  const Mat nodes =
      hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}}).graph.nodes;
  const Mat za = NerpModelAdapter(*a.model).encode(nodes, 1, {});
  const Mat zb = NerpModelAdapter(*b.model).encode(nodes, 1, {});
  EXPECT_TRUE(za.isApprox(NerpModelAdapter(net).encode(nodes, 1, {}), 1e-6f));
  EXPECT_LT((za - zb).cwiseAbs().maxCoeff(), 1e-2f * std::max(1.0f, za.cwiseAbs().maxCoeff()));
  EXPECT_FALSE(za.isApprox(zb, 1e-7f));  // F16 really was narrower
  try {
    load_core_model((dir / "wrong").string());
    FAIL() << "loaded weights of another architecture";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("model.safetensors"), std::string::npos) << m;
    EXPECT_NE(m.find("encoder."), std::string::npos) << m;
  }
  try {
    load_core_model((dir / "missing").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  // A collision-net run folder: model section + num_points.
  fs::create_directories(dir / "coll");
  atomic_write((dir / "coll" / "config.yaml").string(),
               "model:\n  sa1_hidden: [8, 8]\n  sa2_hidden: [8]\n  global_hidden: [16]\n"
               "  head_hidden: [8]\n  num_points: 96\n");
  nn::CollisionNetConfig cc;
  cc.sa1_hidden = {8, 8};
  cc.sa2_hidden = {8};
  cc.global_hidden = {16};
  cc.head_hidden = {8};
  nn::CollisionNet<float> cnet(cc, init);
  nn::save_weights(cnet, (dir / "coll" / "model.safetensors").string(), safetensors::DType::F16);
  const LoadedCollisionNet c = load_collision_net((dir / "coll").string());
  EXPECT_EQ(c.num_points, 96);
  EXPECT_EQ(c.config.sa1_hidden, cc.sa1_hidden);
  fs::remove_all(dir);
}

// A δ-proposal 2 cm off the goal, judged a goal move: goal_snap_radius executes p_T - p_t
// instead when the proposal is within the radius, and leaves it alone otherwise.
TEST(NerpPlanner, GoalSnapExecutesTheObservedGoalTranslation) {
  class OffByTwoCm : public ScriptedModel {
   public:
    Mat propose(const Mat& z, const Mat&, bool, Rng&) const override {
      Mat d(z.rows(), 3);
      for (Index b = 0; b < z.rows(); ++b)
        d.row(b) = z.block<1, 3>(b, 3) - z.block<1, 3>(b, 0) + Vec3(0.02f, 0, 0).transpose();
      return d;
    }
    Mat goal_logits(const Mat& z, const Mat&, const Mat& delta) const override {
      Mat out(z.rows(), 1);
      for (Index b = 0; b < z.rows(); ++b)
        out(b, 0) = (z.block<1, 3>(b, 0) + delta.row(b) - z.block<1, 3>(b, 3)).norm() < 0.03f
                        ? 10.0f
                        : -10.0f;
      return out;
    }
  };
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p =
      hand_made({{-0.2f, 0, 0}, {0.2f, 0.1f, 0}}, {{-0.1f, -0.1f, 0}, {0.2f, 0.1f, 0}});
  const Vec3 goal = (p.graph.nodes.block<1, 3>(0, 3) - p.graph.nodes.block<1, 3>(0, 0)).transpose();
  OffByTwoCm model;
  for (const double radius : {0.0, 0.01, 0.05}) {
    PlannerConfig cfg;
    cfg.collision = CollisionMode::kNone;
    cfg.goal_snap_radius = radius;
    NerpPlanner planner(cfg, model, nullptr);
    Rng rng(1);
    const Decision d = planner.decide(context(p, table, 4), rng);
    ASSERT_EQ(d.node, 0) << radius;
    ASSERT_TRUE(d.to_goal) << radius;
    const double off = (d.delta - goal).head<2>().norm();
    if (radius >= 0.02)
      EXPECT_LT(off, 1e-6) << radius;
    else
      EXPECT_NEAR(off, 0.02, 1e-5) << radius;
  }
}

// A goal move that failed in execution (the world unchanged since) is not proposed again: with
// the memory on, no proposal of the same node near the failed destination is accepted and the
// planner moves something else or goes elsewhere; with it off (the paper's), it repeats.
TEST(NerpPlanner, DoesNotRepeatAMoveThatFailedInExecution) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p =
      hand_made({{-0.2f, 0, 0}, {0.2f, 0.1f, 0}}, {{-0.1f, -0.1f, 0}, {0.1f, 0.15f, 0}});
  ScriptedModel model;
  PlannerConfig cfg = swap_config();
  cfg.collision = CollisionMode::kNone;
  cfg.goal_snap_radius = 0.05;
  Rng first_rng(3);
  const Decision first = NerpPlanner(cfg, model, nullptr).decide(context(p, table, 4), first_rng);
  ASSERT_GE(first.node, 0);
  ASSERT_TRUE(first.to_goal);
  const Vec3 from = p.graph.nodes.block<1, 3>(first.node, 0).transpose();
  const std::vector<FailedMove> failed{{from, from + first.delta}};
  for (const double radius : {0.0, 0.03}) {
    cfg.failed_move_radius = radius;
    NerpPlanner planner(cfg, model, nullptr);
    DecisionContext ctx = context(p, table, 4);
    ctx.failed_moves = &failed;
    Rng rng(3);
    const Decision d = planner.decide(ctx, rng);
    ASSERT_GE(d.node, 0) << radius;
    const bool repeats =
        d.node == first.node && (from + d.delta - failed[0].to).head<2>().norm() < 0.03f;
    EXPECT_EQ(repeats, radius == 0.0)
        << "radius " << radius << ": node " << d.node << " delta " << d.delta.transpose();
    if (radius > 0 && d.node == first.node) {
      for (Index b = 0; b < d.proposals.rows(); ++b) {
        if (d.rejected[static_cast<std::size_t>(b)]) continue;
        EXPECT_GE((from + Vec3(d.proposals.row(b).transpose()) - failed[0].to).head<2>().norm(),
                  0.03f);
      }
    }
  }
  // Another object's failure, or the same object from elsewhere, blocks nothing.
  cfg.failed_move_radius = 0.03;
  const std::vector<FailedMove> elsewhere{{from + Vec3(0.05f, 0, 0), from + first.delta}};
  DecisionContext ctx = context(p, table, 4);
  ctx.failed_moves = &elsewhere;
  Rng rng(3);
  const Decision d = NerpPlanner(cfg, model, nullptr).decide(ctx, rng);
  EXPECT_EQ(d.node, first.node);
  EXPECT_LT((d.delta - first.delta).norm(), 1e-6f);
}

// robot_aware (issue 19): a robot that cannot take node 1 at all and cannot put node 0 down at
// x > 0. With `full` the planner moves node 0 only, never to x > 0, marks those proposals 2
// (beyond the robot) and reports node 1 as ungraspable; with `grasp` it reports node 1 and moves
// node 0 without asking about moves; with `off` the robot is not asked.
class ScriptedRobot : public MoveFeasibility {
 public:
  void locate_robot(const sim::TableSpec&, const Eigen::Isometry3d&) override {}
  void prepare(const Perceived& per, const sim::TableSpec&) override {
    observed = per.graph.nodes;
    ++prepared;
  }
  bool graspable(int node) const override { return node != 1; }
  bool feasible(int node, const Vec3& to, const Mat& offsets) override {
    ++asked;
    EXPECT_EQ(offsets.rows(), observed.rows());
    return node == 0 && observed(0, 0) + to.x() <= 0.0f;
  }
  Mat observed;
  int prepared = 0, asked = 0;
};

// One decision of the scripted planner on `p` with the robot `robot` at level `aware`.
Decision decide_for_robot(const Perceived& p, RobotAware aware, ScriptedRobot& robot,
                          std::uint64_t seed) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  ScriptedModel model;
  PlannerConfig cfg = swap_config();
  cfg.collision = CollisionMode::kNone;
  cfg.robot_aware = aware;
  DecisionContext ctx = context(p, table, 4);
  ctx.feasibility = &robot;
  Rng rng(seed);
  return NerpPlanner(cfg, model, nullptr).decide(ctx, rng);
}

TEST(NerpPlanner, RobotAwarePlanningRejectsWhatTheRobotCannotDo) {
  // Node 0 belongs at x = +0.1 (beyond the robot), node 1 at x = -0.2.
  const Perceived p =
      hand_made({{-0.2f, 0.1f, 0}, {0.2f, -0.1f, 0}}, {{0.1f, 0.1f, 0}, {-0.2f, -0.15f, 0}});
  for (const RobotAware aware : {RobotAware::kOff, RobotAware::kGrasp, RobotAware::kFull}) {
    ScriptedRobot robot;
    const Decision d = decide_for_robot(p, aware, robot, 7);
    if (aware == RobotAware::kOff) {
      EXPECT_EQ(robot.prepared + robot.asked, 0);
      EXPECT_TRUE(d.ungraspable.empty());
      continue;
    }
    if (aware == RobotAware::kGrasp) {
      EXPECT_EQ(robot.prepared, 1);
      EXPECT_EQ(robot.asked, 0);
      EXPECT_EQ(d.ungraspable, std::vector<int>{1});
      EXPECT_EQ(d.node, 0) << d.reason;
      for (const std::uint8_t why : d.rejected) EXPECT_NE(why, 2);
      for (const Decision::ImaginedStep& st : d.imagined) EXPECT_NE(st.node, 1);
      continue;
    }
    EXPECT_EQ(robot.prepared, 1);
    EXPECT_GT(robot.asked, 0);
    EXPECT_EQ(d.ungraspable, std::vector<int>{1});
    ASSERT_EQ(d.node, 0) << d.reason;
    EXPECT_LE(p.graph.nodes(0, 0) + d.delta.x(), 0.0f);
    int beyond = 0;
    for (Index b = 0; b < d.proposals.rows(); ++b) {
      const bool past = p.graph.nodes(0, 0) + d.proposals(b, 0) > 0.0f;
      const std::uint8_t why = d.rejected[static_cast<std::size_t>(b)];
      if (why == 2) {
        EXPECT_TRUE(past) << "proposal " << b;
      }
      if (past) {
        EXPECT_NE(why, 0) << "proposal " << b;  // 2, or 1 when also off the table
      }
      beyond += why == 2 ? 1 : 0;
    }
    EXPECT_GT(beyond, 0);  // the scripted proposals do aim at the goal beyond the robot
    for (const Decision::ImaginedStep& st : d.imagined) EXPECT_NE(st.node, 1);
  }
}

// planner.robot_aware: the three levels by name, the booleans of configs recorded before the
// grasp level (false = off, true = full), anything else refused with the file and the key.
TEST(NerpPlanner, RobotAwareKeyReadsItsLevels) {
  const auto read = [](const std::string& v) {
    return PlannerConfig::from_config(Config::parse("robot_aware: " + v + "\n", "p.yaml"))
        .robot_aware;
  };
  EXPECT_EQ(read("off"), RobotAware::kOff);
  EXPECT_EQ(read("false"), RobotAware::kOff);
  EXPECT_EQ(read("grasp"), RobotAware::kGrasp);
  EXPECT_EQ(read("full"), RobotAware::kFull);
  EXPECT_EQ(read("true"), RobotAware::kFull);
  EXPECT_EQ(PlannerConfig::from_config(Config::parse("n_rollouts: 4\n", "p.yaml")).robot_aware,
            RobotAware::kOff);
  try {
    read("sometimes");
    FAIL() << "accepted robot_aware: sometimes";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("p.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("robot_aware"), std::string::npos) << m;
  }
}

// When every node the robot can grasp is at its goal, the planner stops (robot_aware) instead of
// trying the ungraspable one until the failure budget ends the episode.
TEST(NerpPlanner, RobotAwarePlanningStopsWhenOnlyUngraspableNodesAreLeft) {
  const Perceived p =
      hand_made({{-0.2f, 0.1f, 0}, {0.2f, -0.1f, 0}}, {{-0.2f, 0.1f, 0}, {-0.2f, -0.15f, 0}});
  for (const RobotAware aware : {RobotAware::kOff, RobotAware::kGrasp, RobotAware::kFull}) {
    ScriptedRobot robot;
    const Decision d = decide_for_robot(p, aware, robot, 9);
    if (aware == RobotAware::kOff) {
      EXPECT_FALSE(d.stop);
      EXPECT_EQ(d.node, 1);  // the only node off its goal
      continue;
    }
    EXPECT_TRUE(d.stop) << d.reason;
    EXPECT_EQ(d.ungraspable, std::vector<int>{1});
    EXPECT_NE(d.reason.find("no grasp"), std::string::npos) << d.reason;
  }
}

// The snap happens before the checks: a snapped δ that lands the object on another one is
// rejected by the collision model like any proposal (it used to be swapped in after them).
TEST(NerpPlanner, SnappedProposalsAreCollisionChecked) {
  class NearGoal : public ScriptedModel {  // every proposal 7 cm short of p_T - p_t
   public:
    Mat propose(const Mat& z, const Mat&, bool, Rng&) const override {
      Mat d(z.rows(), 3);
      for (Index b = 0; b < z.rows(); ++b)
        d.row(b) = z.block<1, 3>(b, 3) - z.block<1, 3>(b, 0) - Vec3(0.07f, 0, 0).transpose();
      return d;
    }
  };
  const sim::TableSpec table{0.8, 0.6, 0.04};
  // Node 0's goal is where node 1 stands (node 1 is at its goal): the exact goal move collides.
  const Perceived p = hand_made({{-0.2f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {0.1f, 0, 0}});
  NearGoal model;
  test::GeometricCollision coll(0.005f);
  PlannerConfig cfg;
  cfg.goal_snap_radius = 0.08;
  cfg.n_rollouts = 2;
  cfg.skip_nodes_at_goal = true;  // only node 0 is drawn
  NerpPlanner planner(cfg, model, &coll);
  Rng rng(1);
  const Decision d = planner.decide(context(p, table, 2), rng);
  EXPECT_EQ(d.node, -1) << d.delta.transpose();  // nothing executable: every δ snapped and hit
  EXPECT_GT(coll.scored, 0);
  cfg.goal_snap_radius = 0;  // unsnapped, 7 cm short leaves a 1 cm gap between the 3 cm clouds
  NerpPlanner plain(cfg, model, &coll);
  const Decision u = plain.decide(context(p, table, 2), rng);
  EXPECT_EQ(u.node, 0);
  EXPECT_NEAR(u.delta.x(), 0.3f - 0.07f, 1e-5f);
}

// skip_nodes_at_goal: a selector that prefers the node already at its goal is overruled.
TEST(NerpPlanner, SkipNodesAtGoalLeavesThemOutOfTheDraw) {
  class LovesNodeOne : public ScriptedModel {
   public:
    Mat selector_logits(const Mat& z) const override {
      Mat out(z.rows(), 1);
      const Index n = 2;
      for (Index r = 0; r < z.rows(); ++r) out(r, 0) = r % n == 1 ? 8.0f : -8.0f;
      return out;
    }
  };
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived p =
      hand_made({{-0.2f, 0, 0}, {0.2f, 0.1f, 0}}, {{-0.1f, -0.1f, 0}, {0.2f, 0.1f, 0}});
  LovesNodeOne model;
  int picked_one[2] = {0, 0};
  for (const bool skip : {false, true}) {
    PlannerConfig cfg;
    cfg.collision = CollisionMode::kNone;
    cfg.skip_nodes_at_goal = skip;
    cfg.n_rollouts = 1;
    NerpPlanner planner(cfg, model, nullptr);
    for (int k = 0; k < 10; ++k) {
      Rng rng(static_cast<std::uint64_t>(k));
      picked_one[skip] += planner.decide(context(p, table, 1), rng).node == 1 ? 1 : 0;
    }
  }
  EXPECT_GE(picked_one[0], 9);  // ρ ≈ 1 vs 3e-4: the model's choice
  EXPECT_EQ(picked_one[1], 0);
}

// storage_fallback: with deterministic proposals (always the goal move) a swap has no
// collision-free proposal at all; the paper's planner gives up (no action), the fallback stores
// one object at a spot clear of both where the other stands and of the other's target, and the
// swap then finishes with two goal moves.
TEST(NerpPlanner, StorageFallbackStoresABlockerWhenEveryProposalCollides) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived start = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}});
  ScriptedModel model;
  test::GeometricCollision collision(0.01f);
  PlannerConfig cfg = swap_config();
  cfg.proposals = ProposalMode::kDeterministic;
  {
    NerpPlanner paper(cfg, model, &collision);
    Rng rng(2);
    const Decision d = paper.decide(context(start, table, 4), rng);
    EXPECT_EQ(d.node, -1);
    EXPECT_FALSE(d.fallback);
  }
  cfg.storage_fallback = true;
  NerpPlanner planner(cfg, model, &collision);
  Perceived p = start;
  Rng rng(2);
  std::vector<Decision> done;
  for (int h = 4; h > 0 && done.size() < 6; --h) {
    const Decision d = planner.decide(context(p, table, h), rng);
    if (d.stop) break;
    ASSERT_GE(d.node, 0) << d.reason;
    apply(p, d);
    done.push_back(d);
  }
  ASSERT_EQ(done.size(), 3u) << "expected storage (fallback), goal, goal";
  EXPECT_TRUE(done[0].fallback);
  EXPECT_FALSE(done[0].to_goal);
  EXPECT_NE(done[0].reason.find("storage fallback"), std::string::npos) << done[0].reason;
  const int stored = done[0].node, other = 1 - stored;
  EXPECT_GE(clearance(start, stored, done[0].delta), 0.01f);
  const Mat moved =
      start.clouds[static_cast<std::size_t>(stored)].rowwise() + done[0].delta.transpose();
  const Mat& other_target = start.target_clouds[static_cast<std::size_t>(other)];
  float to_target = 1e9f;
  for (Index k = 0; k < moved.rows(); ++k)
    to_target =
        std::min(to_target, (other_target.rowwise() - moved.row(k)).rowwise().norm().minCoeff());
  EXPECT_GE(to_target, 0.01f) << "the stored object blocks the other's target";
  ASSERT_EQ(done[0].placement_points.rows(), 1);
  EXPECT_TRUE(done[1].to_goal && !done[1].fallback);
  EXPECT_EQ(done[1].node, other);
  EXPECT_TRUE(done[2].to_goal);
  EXPECT_EQ(done[2].node, stored);
  EXPECT_LT(p.error(), 1e-5);
}

// rollout_storage: a swap (nodes 0 and 1 on each other's targets) beside node 2, whose goal is
// free, with deterministic proposals (always the goal move). Every rollout can only move node
// 2 first and is stuck after it, so the paper's planner imagines one step; with the storage
// search inside the rollouts a rollout goes on (node 2, storage, goal, goal) and ends solved,
// and the episode takes exactly those four actions without a collision.
TEST(NerpPlanner, RolloutStorageLetsARolloutGoOnPastAStuckStep) {
  const sim::TableSpec table{0.8, 0.6, 0.04};
  const Perceived start = hand_made({{-0.1f, 0, 0}, {0.1f, 0, 0}, {0, 0.15f, 0}},
                                    {{0.1f, 0, 0}, {-0.1f, 0, 0}, {0, -0.15f, 0}});
  ScriptedModel model;
  test::GeometricCollision collision(0.01f);
  PlannerConfig cfg = swap_config();
  cfg.proposals = ProposalMode::kDeterministic;
  {
    NerpPlanner paper(cfg, model, &collision);
    Rng rng(4);
    const Decision d = paper.decide(context(start, table, 6), rng);
    EXPECT_EQ(d.node, 2);
    EXPECT_EQ(d.rollout_steps, 1);
    EXPECT_NEAR(d.rollout_error, 0.4, 1e-5);  // nodes 0 and 1 still 20 cm off
  }
  cfg.rollout_storage = true;
  NerpPlanner planner(cfg, model, &collision);
  Perceived p = start;
  Rng rng(4);
  std::vector<Decision> done;
  for (int h = 6; h > 0 && done.size() < 8; --h) {
    const Decision d = planner.decide(context(p, table, h), rng);
    if (d.stop) break;
    ASSERT_GE(d.node, 0) << d.reason;
    if (done.empty()) {
      EXPECT_EQ(d.rollout_steps, 4);
      EXPECT_LT(d.rollout_error, 1e-5);
    }
    EXPECT_GE(clearance(p, d.node, d.delta), 0.01f) << "step " << done.size();
    apply(p, d);
    done.push_back(d);
  }
  ASSERT_EQ(done.size(), 4u);
  int stored = 0;
  for (const Decision& d : done)
    if (d.fallback) {
      ++stored;
      EXPECT_NE(d.reason.find("rollout storage"), std::string::npos) << d.reason;
      EXPECT_EQ(d.proposals.rows(), 1);
    }
  EXPECT_EQ(stored, 1);  // one storage move (from a rollout), three goal moves
  EXPECT_LT(p.error(), 1e-5);
}

}  // namespace
}  // namespace nerp::plan
