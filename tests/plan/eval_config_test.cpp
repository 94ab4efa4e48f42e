// configs/eval/*.yaml parse, and their switches mean what the tables need.
#include <gtest/gtest.h>

#include "core/error.h"
#include "plan/eval_config.h"

namespace nerp::plan {
namespace {

std::string config_file(const std::string& name) {
  return std::string(NERP_SOURCE_DIR) + "/configs/eval/" + name + ".yaml";
}

const MethodSpec& method(const EvalConfig& c, const std::string& name) {
  for (const MethodSpec& m : c.methods)
    if (m.name == name) return m;
  throw Error("no method " + name);
}

TEST(EvalConfig, EveryShippedConfigLoads) {
  for (const char* name : {"table1", "table2", "table3", "unseen"}) {
    const EvalConfig c = EvalConfig::load(config_file(name), {});
    EXPECT_EQ(c.problems, 500) << name;
    EXPECT_GE(c.seeds.size(), 3u) << name;
    EXPECT_FALSE(c.methods.empty()) << name;
    for (const ProblemSetSpec& s : c.problem_sets) {
      EXPECT_NE(s.datagen.find("nerp datagen --config configs/datagen-eval"), std::string::npos)
          << name << " " << s.name;
      EXPECT_EQ(s.data.find("{runs}"), std::string::npos);
    }
  }
}

// The paper's real-robot tasks (issue 19): teleport and Panda side by side, with the paper's
// real-robot budget |K| + 1 and the simulation's 2|K|, on the three robot sets.
TEST(EvalConfig, RobotTasksRunTeleportAndPandaAtBothBudgets) {
  const EvalConfig c = EvalConfig::load(config_file("robot"), {});
  EXPECT_GE(c.seeds.size(), 3u);
  std::vector<std::string> sets;
  for (const ProblemSetSpec& s : c.problem_sets) sets.push_back(s.name);
  EXPECT_EQ(sets, (std::vector<std::string>{"workspace", "swap", "sort"}));
  // The choices made on the validation sets: the base where the arm reaches these tables, and
  // objects no grasp takes skipped, for every row (no effect with teleport).
  EXPECT_DOUBLE_EQ(c.panda.base_offset, 0.30);
  for (const char* name : {"teleport", "panda", "teleport_k1", "panda_k1"}) {
    const MethodSpec& m = method(c, name);
    EXPECT_EQ(m.planner.robot_aware, RobotAware::kGrasp) << name;
    const bool panda = std::string(name).starts_with("panda");
    EXPECT_EQ(m.executor, panda ? "panda" : "teleport") << name;
    EXPECT_EQ(m.episode.horizon, std::string(name).ends_with("_k1") ? HorizonMode::kObjectsPlusOne
                                                                    : HorizonMode::kTwiceObjects)
        << name;
    EXPECT_FALSE(m.panda.physical_grasp) << name;
    EXPECT_EQ(m.episode.failed_moves, FailedMoveForget::kWhenUnblocked) << name;
    EXPECT_EQ(m.episode.perception.table, TableSource::kEstimated) << name;  // as a robot has it
    if (panda) {
      EXPECT_EQ(m.panda.place_yaws.size(), 5u) << name;  // turns at the place
      EXPECT_TRUE(m.panda.guarded_place) << name;        // releases at the first contact
      EXPECT_TRUE(m.panda.undo_turns) << name;           // turns back what it turned
    }
  }
  // The physical grasp's row: the Panda at 2|K| with panda_overrides of its own, which reach no
  // other row.
  const MethodSpec& physical = method(c, "panda_physical");
  EXPECT_EQ(physical.executor, "panda");
  EXPECT_TRUE(physical.panda.physical_grasp);
  EXPECT_DOUBLE_EQ(physical.panda.base_offset, 0.30);
  EXPECT_EQ(physical.panda.place_yaws, method(c, "panda").panda.place_yaws);
  EXPECT_EQ(physical.episode.horizon, HorizonMode::kTwiceObjects);
  EXPECT_FALSE(c.panda.physical_grasp);
  try {
    EvalConfig::load(config_file("robot"),
                     {"methods.panda_physical.panda_overrides=[grip.forse=1]"});
    ADD_FAILURE() << "no error for an unknown key in panda_overrides";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("methods.panda_physical.panda_overrides"),
              std::string::npos)
        << e.what();
  }
}

// The eval configs inherit configs/plan/nerp.yaml (base:) instead of copying it; they must
// resolve to what the copies did, or recorded evaluations would stop resuming.
TEST(EvalConfig, InheritedConfigsResolveAsTheirCopiesDid) {
  for (const char* name : {"table1", "table2", "table3", "unseen"}) {
    const EvalConfig now = EvalConfig::load(config_file(name), {});
    // The one deliberate change since: the table perceived, not given (issue 18,
    // configs/plan/nerp.yaml).
    const EvalConfig before =
        EvalConfig::load(std::string(NERP_TEST_DATA) + "/eval-configs-55ef537/" + name + ".yaml",
                         {"episode.perception.table=estimated"});
    EXPECT_TRUE(same_evaluation(before.fingerprint, now.fingerprint)) << name;
    EXPECT_TRUE(same_evaluation(now.fingerprint, before.fingerprint)) << name;
    // Not vacuous: a changed planner key is another evaluation.
    EXPECT_FALSE(same_evaluation(
        before.fingerprint,
        EvalConfig::load(config_file(name), {"planner.stop_tolerance=0.004"}).fingerprint))
        << name;
  }
  // Key order does not matter; a method one side lacks does not either, a changed one does.
  EXPECT_EQ(eval_fingerprint("b: 1\na: {y: 2, x: 3}\n"),
            eval_fingerprint("a: {x: 3, y: 2}\nb: 1\n"));
  EXPECT_TRUE(
      same_evaluation("m: 1\nmethods: {a: {p: 1}}\n", "m: 1\nmethods: {a: {p: 1}, b: {p: 2}}\n"));
  EXPECT_FALSE(
      same_evaluation("m: 1\nmethods: {a: {p: 1}}\n", "m: 1\nmethods: {a: {p: 3}, b: {p: 2}}\n"));
  EXPECT_FALSE(same_evaluation("m: 1\nmethods: {a: {p: 1}}\n", "m: 2\nmethods: {a: {p: 1}}\n"));
  // A folder keeps every method it has seen, so a method left out later stays fixed.
  const std::string u =
      union_fingerprint("m: 1\nmethods: {a: {p: 1}}\n", "m: 1\nmethods: {b: {p: 2}}\n");
  EXPECT_TRUE(same_evaluation(u, "m: 1\nmethods: {a: {p: 1}, b: {p: 2}}\n"));
  EXPECT_FALSE(same_evaluation(u, "m: 1\nmethods: {a: {p: 5}}\n"));
}

TEST(EvalConfig, TableOneHasTheFourMethodsAndOverridesWork) {
  const EvalConfig c = EvalConfig::load(config_file("table1"),
                                        {"problems=50", "runs=/data/runs", "only=[expert,random]"});
  EXPECT_EQ(c.problems, 50);
  ASSERT_EQ(c.methods.size(), 2u);
  EXPECT_EQ(c.methods[0].kind, PolicyKind::kExpert);
  EXPECT_EQ(c.methods[1].kind, PolicyKind::kRandom);
  EXPECT_EQ(c.methods[1].collision, "models/default/collision");  // the shipped model
  EXPECT_EQ(c.problem_sets[0].data, "/data/runs/eval/objects-5");
  const EvalConfig all = EvalConfig::load(config_file("table1"), {});
  // and NeRP in paper mode, NeRP with the Panda executor, the two matched baselines, NeRP on
  // the simulator's table and NeRP with a noisy, quantised depth camera
  EXPECT_EQ(all.methods.size(), 10u);
  EXPECT_EQ(all.methods[8].episode.perception.table, TableSource::kTrue);
  EXPECT_DOUBLE_EQ(all.methods[9].episode.view.render.noise.quantisation, 0.00025);
  EXPECT_EQ(all.methods[1].episode.perception.table, TableSource::kEstimated);  // the default
  // problems, seeds and only do not change what an episode means; a planner key does.
  EXPECT_EQ(c.fingerprint,
            EvalConfig::load(config_file("table1"), {"runs=/data/runs"}).fingerprint);
  EXPECT_EQ(all.fingerprint,
            EvalConfig::load(config_file("table1"), {"seeds=[4,5,6]"}).fingerprint);
  EXPECT_NE(all.fingerprint,
            EvalConfig::load(config_file("table1"), {"planner.n_rollouts=8"}).fingerprint);
}

TEST(EvalConfig, TableThreeAblationSwitches) {
  const EvalConfig c = EvalConfig::load(config_file("table3"), {});
  EXPECT_EQ(method(c, "nerp").planner.selector, SelectorMode::kModel);
  EXPECT_EQ(method(c, "nerp").planner.proposals, ProposalMode::kStochastic);
  EXPECT_EQ(method(c, "no_selector").planner.selector, SelectorMode::kRandom);
  EXPECT_EQ(method(c, "no_selector").planner.goal, GoalMode::kModel);
  EXPECT_EQ(method(c, "no_goal").planner.goal, GoalMode::kRandom);
  EXPECT_EQ(method(c, "no_dropout").planner.proposals, ProposalMode::kDeterministic);
  // A method's overrides stay its own; the shared section can still be changed for all.
  const EvalConfig o = EvalConfig::load(config_file("table3"), {"planner.n_rollouts=9"});
  EXPECT_EQ(method(o, "no_goal").planner.n_rollouts, 9);
  EXPECT_EQ(method(o, "nerp").planner.goal, GoalMode::kModel);
}

// Paper mode is Algorithm 1 as the paper gives it: the six switches that are not in the paper
// off; shipped mode has them on (configs/plan/nerp.yaml).
void expect_mode(const MethodSpec& m, bool paper) {
  SCOPED_TRACE(m.name + (paper ? ": paper mode" : ": shipped mode"));
  EXPECT_EQ(m.planner.goal_snap_radius > 0, !paper);
  EXPECT_EQ(m.planner.skip_nodes_at_goal, !paper);
  EXPECT_EQ(m.planner.failed_move_radius > 0, !paper);
  EXPECT_EQ(m.planner.storage_fallback, !paper);
  EXPECT_EQ(m.episode.perception.node_position.kind,
            paper ? graph::NodePosition::Kind::kCentroid : graph::NodePosition::Kind::kTop);
  EXPECT_EQ(m.episode.perception.registration.enabled, !paper);
}

TEST(EvalConfig, PaperModeRowsRunAlgorithmOneAsThePaperGivesIt) {
  const EvalConfig t1 = EvalConfig::load(config_file("table1"), {});
  expect_mode(method(t1, "nerp_paper"), true);
  expect_mode(method(t1, "nerp"), false);
  // The paper's planner gets the nets trained on the inputs it gives them (centroid nodes).
  EXPECT_EQ(method(t1, "nerp_paper").model, "models/paper-mode/core");
  EXPECT_EQ(method(t1, "nerp").model, "models/default/core");
  EXPECT_EQ(method(t1, "nerp_paper").planner.n_rollouts, method(t1, "nerp").planner.n_rollouts);

  const EvalConfig t3 = EvalConfig::load(config_file("table3-paper"), {"runs=/data/runs"});
  ASSERT_EQ(t3.methods.size(), 10u);
  for (const MethodSpec& m : t3.methods) {
    const bool paper = m.name.size() > 6 && m.name.substr(m.name.size() - 6) == "_paper";
    expect_mode(m, paper);
  }
  for (const std::string mode : {"", "_paper"}) {
    EXPECT_EQ(method(t3, "nerp" + mode).planner.proposals, ProposalMode::kStochastic);
    EXPECT_EQ(method(t3, "no_selector" + mode).planner.selector, SelectorMode::kRandom);
    EXPECT_EQ(method(t3, "no_goal" + mode).planner.goal, GoalMode::kRandom);
    // w/o dropout: the model trained without it; the dropout model run deterministically is
    // a row of its own.
    const MethodSpec& nd = method(t3, "no_dropout" + mode);
    const std::string recipe = mode.empty() ? "nerp" : "nerp-occupancy";
    EXPECT_EQ(nd.model, "/data/runs/" + recipe + "-no-dropout");
    EXPECT_NE(nd.train.find("nerp train --config configs/train/" + recipe + "-no-dropout.yaml"),
              std::string::npos);
    EXPECT_EQ(nd.paper, "no_dropout");
    const MethodSpec& det = method(t3, "deterministic" + mode);
    EXPECT_EQ(det.model, method(t3, "nerp" + mode).model);
    EXPECT_EQ(method(t3, "no_selector" + mode).model, method(t3, "nerp" + mode).model);
    EXPECT_EQ(det.planner.proposals, ProposalMode::kDeterministic);
    EXPECT_EQ(det.paper, "");  // not the paper's ablation: no paper numbers beside it
  }
}

TEST(EvalConfig, PaperModeIsOneKeyWhoseSwitchesARowMayStillChange) {
  const EvalConfig c = EvalConfig::load(
      config_file("table1"), {"methods.nerp_paper.planner_overrides=[storage_fallback=true]"});
  EXPECT_TRUE(method(c, "nerp_paper").paper_mode);
  EXPECT_FALSE(method(c, "nerp").paper_mode);
  EXPECT_TRUE(method(c, "nerp_paper").planner.storage_fallback);  // its own override wins
  EXPECT_EQ(method(c, "nerp_paper").planner.goal_snap_radius, 0.0);
  for (const auto& [o, expected] : std::vector<std::pair<std::string, std::string>>{
           {"methods.heuristic.mode=paper", "methods.heuristic.mode: paper is a mode of NeRP's"},
           {"methods.nerp.mode=papr", "methods.nerp.mode: expected one of 'shipped', 'paper'"}}) {
    try {
      EvalConfig::load(config_file("table1"), {o});
      ADD_FAILURE() << o << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(EvalConfig, MatchedBaselinesGetThePlannersNonLearnedSettings) {
  const EvalConfig c = EvalConfig::load(config_file("table1"), {});
  const PlannerConfig& planner = method(c, "nerp").planner;
  const HeuristicParams& h = method(c, "heuristic_matched").heuristic;
  const RandomRolloutParams& r = method(c, "random_matched").random;
  for (const HeuristicParams* p : {&h, &r.heuristic}) {
    EXPECT_DOUBLE_EQ(p->collision_threshold, planner.collision_threshold);
    EXPECT_DOUBLE_EQ(p->failed_move_radius, planner.failed_move_radius);
    EXPECT_DOUBLE_EQ(p->goal_tolerance, planner.stop_tolerance);
    EXPECT_TRUE(p->no_action_retry);
  }
  EXPECT_EQ(r.n_rollouts, planner.n_rollouts);
  EXPECT_EQ(method(c, "heuristic_matched").episode.max_failed_executions,
            method(c, "nerp").episode.max_failed_executions);
  EXPECT_EQ(h.storage_candidates, planner.storage_candidates);
  EXPECT_EQ(r.heuristic.storage_rounds, planner.storage_rounds);
  // One source: a planner key changes the matched rows with it.
  const EvalConfig o = EvalConfig::load(
      config_file("table1"), {"planner.collision_threshold=0.3", "planner.n_rollouts=8"});
  EXPECT_DOUBLE_EQ(method(o, "heuristic_matched").heuristic.collision_threshold, 0.3);
  EXPECT_EQ(method(o, "random_matched").random.n_rollouts, 8);
  EXPECT_DOUBLE_EQ(method(o, "heuristic").heuristic.collision_threshold, 0.5);
  // A setting beside match_planner would contradict it.
  try {
    EvalConfig::load(config_file("table1"),
                     {"methods.random_matched.settings.collision_threshold=0.5"});
    ADD_FAILURE() << "a setting beside match_planner accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("methods.random_matched.settings.collision_threshold: "
                                         "set by match_planner"),
              std::string::npos)
        << e.what();
  }
  // The unmatched rows keep the paper's baselines (today's behaviour).
  const HeuristicParams& plain = method(c, "heuristic").heuristic;
  EXPECT_EQ(plain.failed_move_radius, 0.0);
  EXPECT_FALSE(plain.no_action_retry);
  EXPECT_EQ(method(c, "random").random.n_rollouts, 4);
  EXPECT_FALSE(method(c, "random").random.heuristic.no_action_retry);
}

TEST(EvalConfig, EpisodeOverridesChangeOneMethodOnly) {
  const EvalConfig c = EvalConfig::load(
      config_file("table1"),
      {"methods.heuristic.episode_overrides=[perception.segmentation.method=oracle,"
       "max_failed_executions=5]"});
  EXPECT_EQ(method(c, "heuristic").episode.perception.segmentation.method,
            graph::SegmentationMethod::kOracle);
  EXPECT_EQ(method(c, "heuristic").episode.max_failed_executions, 5);
  EXPECT_EQ(method(c, "random").episode.perception.segmentation.method,
            graph::SegmentationMethod::kPcl);
  EXPECT_EQ(method(c, "random").episode.max_failed_executions, 3);
  EXPECT_THROW(EvalConfig::load(config_file("table1"),
                                {"methods.random.episode_overrides=[thresholds=[0.01]]"}),
               Error);
  EXPECT_THROW(
      EvalConfig::load(config_file("table1"), {"methods.random.episode_overrides=[horizon=3k]"}),
      Error);
}

TEST(EvalConfig, TableTwoRowsAreTheObjectCounts) {
  const EvalConfig c = EvalConfig::load(config_file("table2"), {});
  std::vector<std::string> keys;
  for (const ProblemSetSpec& s : c.problem_sets) keys.push_back(s.paper);
  EXPECT_EQ(keys, (std::vector<std::string>{"2", "3", "4", "6", "7", "8"}));
  EXPECT_NE(c.problem_sets[1].datagen.find("scene.num_objects=3"), std::string::npos);
}

TEST(EvalConfig, TableOneRunsNerpWithBothExecutors) {
  const EvalConfig c = EvalConfig::load(config_file("table1"), {"panda.mppi.samples=32"});
  EXPECT_EQ(method(c, "nerp").executor, "teleport");
  EXPECT_EQ(method(c, "expert").executor, "teleport");
  const MethodSpec& panda = method(c, "nerp_panda");
  EXPECT_EQ(panda.executor, "panda");
  EXPECT_EQ(panda.kind, PolicyKind::kNerp);
  EXPECT_EQ(panda.model, method(c, "nerp").model);
  EXPECT_EQ(panda.collision, method(c, "nerp").collision);
  EXPECT_EQ(c.panda.mppi.samples, 32);  // the eval-level panda section is read
  EXPECT_NE(c.fingerprint,
            EvalConfig::load(config_file("table1"), {"panda.mppi.samples=16"}).fingerprint);
}

TEST(EvalConfig, ExecutorIsCheckedAndOptional) {
  auto message = [](const std::string& file, const std::vector<std::string>& ov) {
    try {
      EvalConfig::load(config_file(file), ov);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string bad = message("table1", {"methods.nerp.executor=robot"});
  EXPECT_NE(bad.find("methods.nerp.executor"), std::string::npos) << bad;
  EXPECT_NE(bad.find("robot"), std::string::npos) << bad;
  // The model-based expert never perceives: the Panda has no cloud to grasp from.
  const std::string expert = message("table1", {"methods.expert.executor=panda"});
  EXPECT_NE(expert.find("methods.expert.executor"), std::string::npos) << expert;
  EXPECT_NE(message("table1", {"panda.max_placemnts=3"}).find("panda.max_placemnts"),
            std::string::npos);
  // Configs that never mention an executor keep teleport and get no panda keys in their dump
  // (so their fingerprints, and the episodes recorded under them, stay valid).
  const EvalConfig t3 = EvalConfig::load(config_file("table3"), {});
  for (const MethodSpec& m : t3.methods) EXPECT_EQ(m.executor, "teleport") << m.name;
  EXPECT_EQ(t3.resolved.find("executor"), std::string::npos);
  EXPECT_EQ(t3.resolved.find("panda"), std::string::npos);
  const EvalConfig p3 = EvalConfig::load(config_file("table3"), {"methods.nerp.executor=panda"});
  EXPECT_EQ(method(p3, "nerp").executor, "panda");
  EXPECT_EQ(method(p3, "no_goal").executor, "teleport");
  EXPECT_NE(p3.resolved.find("panda"), std::string::npos);  // defaults recorded once used
}

// planner.rollout_storage came after evaluations were recorded: a config without it keeps
// its resolved dump (and so its fingerprint and episodes); given, it is read and validated.
TEST(EvalConfig, RolloutStorageIsOptional) {
  const EvalConfig t1 = EvalConfig::load(config_file("table1"), {});
  EXPECT_EQ(t1.resolved.find("rollout_storage"), std::string::npos);
  EXPECT_FALSE(method(t1, "nerp").planner.rollout_storage);
  const EvalConfig on = EvalConfig::load(config_file("table1"), {"planner.rollout_storage=true"});
  EXPECT_TRUE(method(on, "nerp").planner.rollout_storage);
  EXPECT_NE(on.fingerprint, t1.fingerprint);
  EXPECT_THROW(EvalConfig::load(config_file("table1"), {"planner.rollout_storage=often"}), Error);
}

TEST(EvalConfig, BadInputNamesTheKey) {
  auto message = [](const std::vector<std::string>& ov) {
    try {
      EvalConfig::load(config_file("table1"), ov);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"methods.expert.settings.goal_tolerence=0.1"}).find("goal_tolerance"),
            std::string::npos);
  EXPECT_NE(message({"only=[nope]"}).find("no method 'nope'"), std::string::npos);
  EXPECT_NE(message({"methods.nerp.policy=magic"}).find("methods.nerp.policy"), std::string::npos);
  EXPECT_NE(message({"methods.nerp.planner_overrides=[selector=best]"}).find("planner.selector"),
            std::string::npos);
  EXPECT_NE(message({"primary_threshold=0.003"}).find("primary_threshold"), std::string::npos);
  EXPECT_NE(message({"seeds=[1,1]"}).find("repeated"), std::string::npos);
}

}  // namespace
}  // namespace nerp::plan
