// Regression check of NerpPlanner::decide: a few decisions on small hand-made scenes under the
// paper's planner, the shipped switches and the ablations, compared with traces recorded from
// the code before decide() was split into named stages (commit b11a506, branch planner-stages:
// the ~350-line decide). Every random draw of the planner feeds into what is compared (the
// chosen node and δ, every proposal, the collision-check counts, the caller's stream after the
// decisions), so a reordered draw or a changed rule shows up as a different trace. A trace
// that changes on purpose (a new planner behaviour) is re-recorded from the new code and the
// commit says why.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "plan/nerp_planner.h"
#include "plan_test_util.h"

namespace nerp::plan {
namespace {

using test::hand_made;

// The scripted heads of plan_test_util.h, with proposals that are near misses of the goal
// (within 3 cm) half the time and random spots otherwise, so goal_snap_radius has work to do,
// and a selector that prefers nodes further right (+x) and gives nodes at their goal a small
// weight, so that selector: random and skip_nodes_at_goal change the draws.
class NearMissModel : public test::ScriptedModel {
 public:
  Mat selector_logits(const Mat& z) const override {
    Mat out(z.rows(), 1);
    for (Index i = 0; i < z.rows(); ++i)
      out(i, 0) =
          (z.block<1, 3>(i, 0) - z.block<1, 3>(i, 3)).norm() > 0.003f ? 10.0f * z(i, 0) : -1.0f;
    return out;
  }
  Mat propose(const Mat& z, const Mat&, bool stochastic, Rng& rng) const override {
    Mat d(z.rows(), 3);
    for (Index b = 0; b < z.rows(); ++b) {
      const Vec3 goal = (z.block<1, 3>(b, 3) - z.block<1, 3>(b, 0)).transpose();
      if (!stochastic) {
        d.row(b) = goal.transpose();
      } else if (rng.bernoulli(0.5)) {
        const Vec3 miss(static_cast<float>(rng.uniform(-0.03, 0.03)),
                        static_cast<float>(rng.uniform(-0.03, 0.03)), 0.0f);
        d.row(b) = (goal + miss).transpose();
      } else {
        const Vec3 spot(static_cast<float>(rng.uniform(-0.35, 0.35)),
                        static_cast<float>(rng.uniform(-0.25, 0.25)), 0.0f);
        d.row(b) = (spot - z.block<1, 3>(b, 0).transpose()).transpose();
      }
    }
    return d;
  }
};

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}
std::uint64_t fnv(std::uint64_t h, const Mat& m) {
  for (Index r = 0; r < m.rows(); ++r)
    for (Index c = 0; c < m.cols(); ++c) {
      const float v = m(r, c);
      h = fnv(h, &v, sizeof v);
    }
  return h;
}

// One decision as text: the exact floats of δ, the flags, and hashes of everything else the
// Decision holds (proposals, scores, rejections, placement map, reason).
std::string trace(const Decision& d) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv(h, d.proposals);
  h = fnv(h, Mat(d.proposal_scores));
  h = fnv(h, d.rejected.data(), d.rejected.size());
  h = fnv(h, d.placement_points);
  h = fnv(h, Mat(d.placement_cost));
  h = fnv(h, d.reason.data(), d.reason.size());
  char buf[256];
  std::snprintf(buf, sizeof buf, "s%d n%d d(%a,%a,%a) f%d g%d gs%a e%a k%d/%d #%016llx",
                d.stop ? 1 : 0, d.node, double(d.delta.x()), double(d.delta.y()),
                double(d.delta.z()), d.fallback ? 1 : 0, d.to_goal ? 1 : 0, d.goal_score,
                d.rollout_error, d.rollout_steps, d.rollouts, static_cast<unsigned long long>(h));
  return buf;
}

struct Scenario {
  const char* name;
  std::vector<Vec3> now, goal;
  bool failed_goal_move = false;  // node 0's move to its goal failed in execution just now
};

std::vector<Scenario> scenarios() {
  return {
      // Both goals occupied by the other object.
      {"swap", {{-0.1f, 0, 0}, {0.1f, 0, 0}}, {{0.1f, 0, 0}, {-0.1f, 0, 0}}},
      // A cycle of occupied goals (0 -> 1's spot -> 2's spot -> 0's spot) and a free node.
      {"cycle",
       {{-0.15f, 0.05f, 0}, {0, 0.05f, 0}, {0.15f, 0.05f, 0}, {0, -0.18f, 0}},
       {{0, 0.05f, 0}, {0.15f, 0.05f, 0}, {-0.15f, 0.05f, 0}, {0.2f, -0.18f, 0}}},
      // Free goals, but node 0's goal move failed in execution.
      {"failed", {{-0.1f, -0.1f, 0}, {0.1f, -0.1f, 0}}, {{0.2f, 0.1f, 0}, {-0.2f, 0.15f, 0}}, true},
  };
}

struct Switches {
  const char* name;
  void (*set)(PlannerConfig&);
};

void shipped(PlannerConfig& c) {  // the non-paper switches as configs/plan/nerp.yaml sets them
  c.goal_snap_radius = 0.10;
  c.skip_nodes_at_goal = true;
  c.failed_move_radius = 0.03;
  c.storage_fallback = true;
}

std::vector<Switches> switch_sets() {
  return {
      {"paper", [](PlannerConfig&) {}},
      {"shipped", shipped},
      {"shipped+rollout_storage",
       [](PlannerConfig& c) {
         shipped(c);
         c.rollout_storage = true;
       }},
      {"rollout_storage, no fallback, no snap",
       [](PlannerConfig& c) {
         shipped(c);
         c.rollout_storage = true;
         c.storage_fallback = false;
         c.goal_snap_radius = 0;
       }},
      {"shipped, selector=random",
       [](PlannerConfig& c) {
         shipped(c);
         c.selector = SelectorMode::kRandom;
       }},
      {"shipped, goal=random",
       [](PlannerConfig& c) {
         shipped(c);
         c.goal = GoalMode::kRandom;
       }},
      {"shipped, proposals=deterministic",
       [](PlannerConfig& c) {
         shipped(c);
         c.proposals = ProposalMode::kDeterministic;
       }},
      {"rollout_storage, proposals=deterministic",
       [](PlannerConfig& c) {
         c.rollout_storage = true;
         c.proposals = ProposalMode::kDeterministic;
       }},
      {"paper, proposals=deterministic",
       [](PlannerConfig& c) { c.proposals = ProposalMode::kDeterministic; }},
      {"shipped, collision_check=all",
       [](PlannerConfig& c) {
         shipped(c);
         c.collision_check = CollisionCheck::kAll;
       }},
  };
}

// Three decisions, each carried out on the hand-made scene, then the planner's collision
// counts, the model's encoder calls and the caller's stream.
std::string run(const Scenario& sc, const Switches& sw) {
  PlannerConfig cfg;
  cfg.n_rollouts = 4;
  cfg.num_proposals = 8;
  cfg.storage_candidates = 8;
  cfg.storage_rounds = 2;
  sw.set(cfg);
  NearMissModel model;
  test::GeometricCollision collision(0.01f);
  NerpPlanner planner(cfg, model, &collision);
  const sim::TableSpec table{0.8, 0.6, 0.04};
  Perceived p = hand_made(sc.now, sc.goal);
  std::vector<FailedMove> failed;
  if (sc.failed_goal_move) {
    const Vec3 from = p.graph.nodes.block<1, 3>(0, 0).transpose();
    failed.push_back({from, p.graph.nodes.block<1, 3>(0, 3).transpose()});
  }
  Rng rng(11);
  std::string out;
  for (int step = 0; step < 3; ++step) {
    DecisionContext ctx;
    ctx.perceived = &p;
    ctx.table = &table;
    ctx.horizon_left = 4 - step;
    ctx.failed_moves = &failed;
    const Decision d = planner.decide(ctx, rng);
    out += trace(d) + " | ";
    if (d.stop || d.node < 0) continue;
    p.clouds[static_cast<std::size_t>(d.node)].rowwise() += d.delta.transpose();
    p.graph.nodes.block<1, 3>(d.node, 0) += d.delta.transpose();
  }
  const CollisionStats& st = planner.collision_stats();
  char buf[128];
  std::snprintf(buf, sizeof buf, "q%lld p%lld np%lld enc%d rng%016llx",
                static_cast<long long>(st.queries), static_cast<long long>(st.pairs),
                static_cast<long long>(st.net_pairs), model.encode_calls,
                static_cast<unsigned long long>(rng.next_u64()));
  return out + buf;
}

// Recorded from the pre-refactor decide() (see the top of the file), scenario-major.
const char* const kRecorded[] = {
    "s0 n0 d(0x1.0d438p-2,-0x1.444acep-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.951c8fp-5 k4/4 "
    "#2cb94703d25be8bf | s0 n0 d(-0x1.bac49ap-2,-0x1.a22cc6p-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.35287c8p-5 k3/4 #c2aadfa681b9d81d | s0 n1 d(0x1.e73a2cp-4,0x1.c59faep-3,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.98dad8ep-2 k2/4 #ef4ecc1eff8965a0 | q100 p100 np34 enc9 "
    "rng719b3caece494e38",
    "s0 n1 d(-0x1.e3ee8cp-4,0x1.bea618p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.8p-32 k3/4 "
    "#cde5de7b064fe9c5 | s0 n0 d(0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 "
    "k2/4 #bba34275e8696372 | s0 n1 d(-0x1.4f44b8p-4,-0x1.bea618p-4,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.8p-32 k1/4 #5b1f033e39f4a57d | q106 p106 np44 enc7 rng719b3caece494e38",
    "s0 n1 d(-0x1.e3ee8cp-4,0x1.bea618p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.8p-32 k3/4 "
    "#cde5de7b064fe9c5 | s0 n0 d(0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 "
    "k2/4 #bba34275e8696372 | s0 n1 d(-0x1.4f44b8p-4,-0x1.bea618p-4,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.8p-32 k1/4 #5b1f033e39f4a57d | q106 p106 np44 enc7 rng719b3caece494e38",
    "s0 n0 d(0x1.0d438p-2,-0x1.444acep-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.951c8fp-5 k4/4 "
    "#2cb94703d25be8bf | s0 n0 d(-0x1.bac49ap-2,-0x1.a22cc6p-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.35287c8p-5 k3/4 #c2aadfa681b9d81d | s0 n1 d(0x1.e73a2cp-4,0x1.c59faep-3,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.98dad8ep-2 k2/4 #ef4ecc1eff8965a0 | q100 p100 np34 enc9 "
    "rng719b3caece494e38",
    "s0 n0 d(0x1.630494p-2,-0x1.141184p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.8p-32 k3/4 "
    "#bb4c8e1e06f1e52b | s0 n0 d(-0x1.0842d8p-1,-0x1.7ca918p-6,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.0012p-26 k3/4 #9d51b5c1add1f122 | s0 n1 d(-0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.0012p-26 k2/4 #db755b7dde369a99 | q162 p162 np96 enc9 "
    "rng719b3caece494e38",
    "s0 n0 d(0x1.630494p-2,-0x1.141184p-4,0x0p+0) f0 g0 gs-0x1p+0 e0x1.97ef620cp-3 k4/4 "
    "#c9865bea6322b19b | s0 n0 d(-0x1.fc4aa8p-2,0x1.82c81cp-3,0x0p+0) f0 g0 gs-0x1p+0 "
    "e0x1.0012p-26 k3/4 #1d78e1ca05090a0e | s0 n1 d(-0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 "
    "e0x1.0012p-26 k2/4 #0fd2267f6b4b5246 | q92 p92 np27 enc9 rng719b3caece494e38",
    "s0 n1 d(-0x1.b575dp-3,0x1.05efdap-2,0x0p+0) f1 g0 gs-0x1p+0 e-0x1p+0 k0/4 #b5115c6dcb868b6e | "
    "s0 n0 d(0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 k2/4 #b776d23268bfacc5 "
    "| s0 n1 d(0x1.bdc2ep-7,-0x1.05efdap-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 k1/4 "
    "#8ceda4a485720955 | q146 p146 np96 enc5 rng719b3caece494e38",
    "s0 n0 d(0x1.f438b8p-3,-0x1.08ffcap-2,0x0p+0) f1 g0 gs-0x1p+0 e0x1.8p-32 k3/4 "
    "#be4a00933fba76ec | s0 n1 d(-0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 "
    "k2/4 #c3ba161d4c46d4e5 | s0 n0 d(-0x1.6a7c58p-5,0x1.08ffcap-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.8p-32 k1/4 #4648cc097934e665 | q292 p292 np163 enc9 rng719b3caece494e38",
    "s0 n-1 d(0x0p+0,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 e-0x1p+0 k0/4 #66388df1bbb52dbe | s0 n-1 "
    "d(0x0p+0,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 e-0x1p+0 k0/4 #66388df1bbb52dbe | s0 n-1 "
    "d(0x0p+0,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 e-0x1p+0 k0/4 #66388df1bbb52dbe | q288 p288 np288 "
    "enc3 rng719b3caece494e38",
    "s0 n1 d(-0x1.e3ee8cp-4,0x1.bea618p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.8p-32 k3/4 "
    "#cde5de7b064fe9c5 | s0 n0 d(0x1.9999a2p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.8p-32 "
    "k2/4 #bba34275e8696372 | s0 n1 d(-0x1.4f44b8p-4,-0x1.bea618p-4,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.8p-32 k1/4 #5b1f033e39f4a57d | q208 p208 np50 enc7 rng719b3caece494e38",
    "s0 n2 d(-0x1.83b81cp-4,-0x1.463118p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.21925ap-1 k4/4 "
    "#95e23fc70459ad3b | s0 n0 d(-0x1.984b8cp-4,0x1.24b1e8p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.398bdb72p-1 k3/4 #77e8cc6925fd9f7a | s0 n3 d(0x1.984efep-3,0x1.f6162ep-8,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.3ab1a9bcp-1 k2/4 #88b17251c7f132ba | q104 p312 np45 enc9 "
    "rng719b3caece494e38",
    "s0 n2 d(-0x1.fc1fa4p-3,0x1.7b2d08p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.76d21ep-2 k4/4 "
    "#bf83ce064b1407b8 | s0 n1 d(0x1.33333p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.89c9bc2fp-3 k3/4 #490271b8c1e3648a | s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.89c9bc2fp-3 k2/4 #1c4408b9c207b86f | q160 p480 np88 enc9 "
    "rng719b3caece494e38",
    "s0 n2 d(-0x1.fc1fa4p-3,0x1.7b2d08p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.76d21ep-2 k4/4 "
    "#bf83ce064b1407b8 | s0 n1 d(0x1.33333p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.89c9bc2fp-3 k3/4 #490271b8c1e3648a | s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.89c9bc2fp-3 k2/4 #1c4408b9c207b86f | q160 p480 np88 enc9 "
    "rng719b3caece494e38",
    "s0 n2 d(-0x1.83b81cp-4,-0x1.463118p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.21925ap-1 k4/4 "
    "#95e23fc70459ad3b | s0 n0 d(-0x1.984b8cp-4,0x1.24b1e8p-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.398bdb72p-1 k3/4 #77e8cc6925fd9f7a | s0 n3 d(0x1.984efep-3,0x1.f6162ep-8,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.3ab1a9bcp-1 k2/4 #88b17251c7f132ba | q104 p312 np45 enc9 "
    "rng719b3caece494e38",
    "s0 n2 d(-0x1.fc1fa4p-3,0x1.7b2d08p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.76d21ep-2 k4/4 "
    "#bf83ce064b1407b8 | s0 n1 d(0x1.33333p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.89c9bc2fp-3 k3/4 #490271b8c1e3648a | s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.89c9bc2fp-3 k2/4 #1c4408b9c207b86f | q134 p402 np59 enc9 "
    "rng719b3caece494e38",
    "s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 e0x1.9a1d57p-2 k4/4 #edcc92de49dc51ee | "
    "s0 n0 d(-0x1.984b8cp-4,0x1.24b1e8p-4,0x0p+0) f0 g0 gs-0x1p+0 e0x1.09f059p-2 k3/4 "
    "#efc5012d06859b31 | s0 n2 d(-0x1.33333p-2,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 e0x1.09f059p-2 k2/4 "
    "#2f6acdf4c5f29ee3 | q110 p330 np38 enc9 rng719b3caece494e38",
    "s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.3333308p-1 k1/4 "
    "#436125a4438292e5 | s0 n2 d(0x1.bf637p-4,-0x1.18a0e6p-4,0x0p+0) f1 g0 gs-0x1p+0 e-0x1p+0 k0/4 "
    "#2e2a7785587e1089 | s0 n1 d(0x1.33333p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.213d5a8p-1 "
    "k1/4 #6bb92951c07a6275 | q387 p1161 np346 enc6 rng719b3caece494e38",
    "s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.18df7d8p-2 k4/4 "
    "#436125a4438292e5 | s0 n2 d(0x1.20bp-4,-0x1.72dec4p-4,0x0p+0) f1 g0 gs-0x1p+0 e0x1.1011988p-1 "
    "k3/4 #404d23250234759d | s0 n2 d(-0x1.d040e6p-2,0x1.211fa4p-2,0x0p+0) f1 g0 gs-0x1p+0 "
    "e0x1.6f902bp-2 k2/4 #9209f557d81420d9 | q821 p2463 np521 enc9 rng719b3caece494e38",
    "s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.3333308p-1 k1/4 "
    "#436125a4438292e5 | s0 n3 d(0x0p+0,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.3333308p-1 k1/4 "
    "#fdfd9c0626c49795 | s0 n3 d(0x0p+0,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.3333308p-1 k1/4 "
    "#fdfd9c0626c49795 | q382 p1146 np344 enc8 rng719b3caece494e38",
    "s0 n2 d(-0x1.fc1fa4p-3,0x1.7b2d08p-3,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.76d21ep-2 k4/4 "
    "#bf83ce064b1407b8 | s0 n1 d(0x1.33333p-3,0x0p+0,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.89c9bc2fp-3 k3/4 #490271b8c1e3648a | s0 n3 d(0x1.999996p-3,0x0p+0,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.89c9bc2fp-3 k2/4 #1c4408b9c207b86f | q288 p864 np99 enc9 "
    "rng719b3caece494e38",
    "s0 n0 d(0x1.0d438p-2,0x1.eee87ap-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.951c94p-5 k4/4 "
    "#103fa87744998563 | s0 n0 d(-0x1.bac49ap-2,-0x1.a22cc6p-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.3528878p-5 k3/4 #332f9d87307b8323 | s0 n0 d(0x1.c8009ap-2,0x1.ab8cdp-3,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.d333534p-2 k2/4 #265a7ad9574cb8d9 | q92 p92 np10 enc9 "
    "rng719b3caece494e38",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#17168c7df739c168 | s0 n0 d(0x1.47db26p-2,-0x1.9864fcp-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.8p-26 k2/4 #c69c68b8e412caa4 | s0 n0 d(-0x1.4a7f3p-6,0x1.32e61p-2,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.8p-26 k1/4 #2c66d7f428275587 | q54 p54 np4 enc6 rng719b3caece494e38",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#17168c7df739c168 | s0 n0 d(0x1.47db26p-2,-0x1.9864fcp-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.8p-26 k2/4 #c69c68b8e412caa4 | s0 n0 d(-0x1.4a7f3p-6,0x1.32e61p-2,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.8p-26 k1/4 #2c66d7f428275587 | q54 p54 np4 enc6 rng719b3caece494e38",
    "s0 n0 d(0x1.0d438p-2,0x1.eee87ap-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 e0x1.951c94p-5 k4/4 "
    "#110cfc4bbd8cd6ca | s0 n0 d(-0x1.bac49ap-2,-0x1.a22cc6p-5,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.3528878p-5 k3/4 #332f9d87307b8323 | s0 n0 d(0x1.c8009ap-2,0x1.ab8cdp-3,0x0p+0) f0 g0 "
    "gs0x1.7cd33p-15 e0x1.d333534p-2 k2/4 #265a7ad9574cb8d9 | q87 p87 np10 enc9 "
    "rng719b3caece494e38",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#d4b1992f6d70aac2 | s0 n0 d(0x1.47db26p-2,-0x1.9864fcp-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.8p-26 k2/4 #c69c68b8e412caa4 | s0 n0 d(-0x1.4a7f3p-6,0x1.32e61p-2,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.8p-26 k1/4 #2c66d7f428275587 | q56 p56 np4 enc6 rng719b3caece494e38",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g0 gs-0x1p+0 e0x1p-25 k3/4 #5d4bb0f812b58900 "
    "| s0 n0 d(0x1.47db26p-2,-0x1.9864fcp-4,0x0p+0) f0 g0 gs-0x1p+0 e0x1.8p-26 k2/4 "
    "#e462bee623448ac0 | s0 n0 d(-0x1.4a7f3p-6,0x1.32e61p-2,0x0p+0) f0 g0 gs-0x1p+0 e0x1.8p-26 "
    "k1/4 #3a0cd722a5db8d21 | q70 p70 np4 enc8 rng719b3caece494e38",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#b9c6775b11057bb5 | s0 n0 d(0x1.6fd8dcp-2,0x1.4dc588p-4,0x0p+0) f1 g0 gs-0x1p+0 e-0x1p+0 k0/4 "
    "#13c6ac56c9e58adb | s0 n0 d(-0x1.e52d48p-5,0x1.e56dbep-4,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1p-26 k1/4 #18ecd9925d09e6d5 | q43 p43 np1 enc5 rng719b3caece494e38",
    "s0 n0 d(0x1.333334p-2,0x1.9999a4p-3,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#26d5b3cb46ac3bc5 | s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.0f1bbdp-25 k1/4 #b9c6775b11057bb5 | s1 n-1 d(0x0p+0,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 "
    "e-0x1p+0 k0/0 #2cb0217de792eb73 | q44 p44 np0 enc6 rng3ec96828463614ad",
    "s0 n0 d(0x1.333334p-2,0x1.9999a4p-3,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#26d5b3cb46ac3bc5 | s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 "
    "e0x1.0f1bbdp-25 k1/4 #b9c6775b11057bb5 | s1 n-1 d(0x0p+0,0x0p+0,0x0p+0) f0 g0 gs-0x1p+0 "
    "e-0x1p+0 k0/0 #2cb0217de792eb73 | q44 p44 np0 enc6 rng3ec96828463614ad",
    "s0 n1 d(-0x1.333334p-2,0x1.000002p-2,0x0p+0) f0 g1 gs0x1.fffa0cp-1 e0x1.0f1bbdp-25 k2/4 "
    "#17168c7df739c168 | s0 n0 d(0x1.47db26p-2,-0x1.9864fcp-4,0x0p+0) f0 g0 gs0x1.7cd33p-15 "
    "e0x1.8p-26 k2/4 #c69c68b8e412caa4 | s0 n0 d(-0x1.4a7f3p-6,0x1.32e61p-2,0x0p+0) f0 g1 "
    "gs0x1.fffa0cp-1 e0x1.8p-26 k1/4 #2c66d7f428275587 | q146 p146 np9 enc6 rng719b3caece494e38",
};

TEST(NerpPlannerRegression, DecisionsMatchThePreRefactorPlanner) {
  std::vector<std::string> got, names;
  for (const Scenario& sc : scenarios())
    for (const Switches& sw : switch_sets()) {
      got.push_back(run(sc, sw));
      names.push_back(std::string(sc.name) + " / " + sw.name);
    }
  ASSERT_EQ(got.size(), std::size(kRecorded));
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k], kRecorded[k]) << names[k];
}

}  // namespace
}  // namespace nerp::plan
