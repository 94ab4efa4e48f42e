// Aggregation of episode records into the paper's metrics, on hand-made records whose
// expected numbers are worked out below.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "plan/eval_tables.h"

namespace nerp::plan {
namespace {

const std::vector<double> kRadii{0.005, 0.01, 0.02};

EpisodeRecord rec(const std::string& method, std::uint64_t seed, std::int64_t problem,
                  std::vector<std::uint8_t> success, int actions, double error,
                  std::vector<double> times = {0.1}) {
  EpisodeRecord r;
  r.problem_set = "objects-5";
  r.method = method;
  r.seed = seed;
  r.problem = problem;
  r.objects = 5;
  r.thresholds = kRadii;
  r.success = std::move(success);
  r.actions = actions;
  r.final_error = error;
  r.decision_seconds = std::move(times);
  return r;
}

std::vector<EpisodeRecord> two_seeds() {
  return {
      // seed 1: success rates 1/4, 2/4, 3/4; the one 5 mm success took 5 steps, error 2 mm.
      rec("expert", 1, 0, {1, 1, 1}, 5, 0.002, {0.1, 0.3}),
      rec("expert", 1, 1, {0, 1, 1}, 8, 0.007),
      rec("expert", 1, 2, {0, 0, 1}, 10, 0.015),
      rec("expert", 1, 3, {0, 0, 0}, 10, 0.2),
      // seed 2: 2/4 at every radius; 5 mm successes took 7 and 9 steps, errors 4 and 1 mm.
      rec("expert", 2, 0, {1, 1, 1}, 7, 0.004, {0.2}),
      rec("expert", 2, 1, {1, 1, 1}, 9, 0.001, {0.2}),
      rec("expert", 2, 2, {0, 0, 0}, 10, 0.1, {0.2}),
      rec("expert", 2, 3, {0, 0, 0}, 10, 0.1, {0.2}),
      // another method and another set: not part of the expert row
      rec("heuristic", 1, 0, {0, 0, 0}, 10, 0.3),
  };
}

TEST(EvalTables, MeanStdIsTheSampleStatisticAndSkipsNaN) {
  const MeanStd m = mean_std({1.0, 3.0, std::nan(""), 5.0});
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_DOUBLE_EQ(m.std, 2.0);  // sqrt((4 + 0 + 4) / 2)
  EXPECT_EQ(mean_std({}).n, 0);
  EXPECT_DOUBLE_EQ(mean_std({7.0}).std, 0.0);
}

TEST(EvalTables, SuccessPerRadiusStepsAndErrorOnlyOverSuccessesMeanStdOverSeeds) {
  const std::vector<RowSpec> rows{{"objects-5", "expert", "Model-based expert", "expert"}};
  const EvalSummary s = summarize(two_seeds(), rows, kRadii, 0, "table1", "t");
  ASSERT_EQ(s.rows.size(), 1u);
  const ResultRow& r = s.rows[0];
  EXPECT_EQ(r.episodes, 8);
  ASSERT_EQ(r.seeds.size(), 2u);
  EXPECT_EQ(r.seeds[0].seed, 1u);
  EXPECT_DOUBLE_EQ(r.seeds[0].success_rate[0], 0.25);
  EXPECT_DOUBLE_EQ(r.seeds[0].success_rate[1], 0.5);
  EXPECT_DOUBLE_EQ(r.seeds[0].success_rate[2], 0.75);
  EXPECT_EQ(r.seeds[0].successes, 1);
  EXPECT_DOUBLE_EQ(r.seeds[0].steps, 5);
  EXPECT_DOUBLE_EQ(r.seeds[0].final_error, 0.002);
  EXPECT_DOUBLE_EQ(r.seeds[1].steps, 8);
  EXPECT_DOUBLE_EQ(r.seeds[1].final_error, 0.0025);
  // Time per decision: every decision of the seed, successful or not.
  EXPECT_EQ(r.seeds[0].decisions, 5);
  EXPECT_NEAR(r.seeds[0].decision_seconds, (0.1 + 0.3 + 0.1 + 0.1 + 0.1) / 5, 1e-12);

  // Over the seeds: 5 mm 0.25 and 0.5; 2 cm 0.75 and 0.5.
  EXPECT_DOUBLE_EQ(r.success_rate[0].mean, 0.375);
  EXPECT_NEAR(r.success_rate[0].std, std::sqrt(2 * 0.125 * 0.125), 1e-12);
  EXPECT_DOUBLE_EQ(r.success_rate[2].mean, 0.625);
  EXPECT_DOUBLE_EQ(r.steps.mean, 6.5);
  EXPECT_NEAR(r.steps.std, std::sqrt(2 * 1.5 * 1.5), 1e-12);
  EXPECT_NEAR(r.final_error.mean, 0.00225, 1e-12);
  // Pooled over the successful episodes: steps 5, 7, 9.
  EXPECT_EQ(r.steps_spread.n, 3);
  EXPECT_DOUBLE_EQ(r.steps_spread.mean, 7);
  EXPECT_DOUBLE_EQ(r.steps_spread.std, 2);
  ASSERT_TRUE(r.paper.has_value());
  EXPECT_DOUBLE_EQ(r.paper->success_mean, 90.67);
}

TEST(EvalTables, AnotherPrimaryRadiusChangesWhichEpisodesCountForSteps) {
  const std::vector<RowSpec> rows{{"objects-5", "expert", "e", ""}};
  const EvalSummary s = summarize(two_seeds(), rows, kRadii, 2, "none", "t");
  // At 2 cm seed 1 has three successes: 5, 8 and 10 steps.
  EXPECT_EQ(s.rows[0].seeds[0].successes, 3);
  EXPECT_NEAR(s.rows[0].seeds[0].steps, 23.0 / 3, 1e-12);
  EXPECT_FALSE(s.rows[0].paper.has_value());
}

TEST(EvalTables, RowsWithoutSuccessesOrRecordsAreUndefinedNotZero) {
  const std::vector<RowSpec> rows{{"objects-5", "heuristic", "h", "heuristic"},
                                  {"objects-5", "random", "r", "random"}};
  const EvalSummary s = summarize(two_seeds(), rows, kRadii, 0, "table1", "t");
  EXPECT_EQ(s.rows[0].episodes, 1);
  EXPECT_DOUBLE_EQ(s.rows[0].success_rate[0].mean, 0);
  EXPECT_EQ(s.rows[0].steps.n, 0);
  EXPECT_EQ(s.rows[1].episodes, 0);
  EXPECT_EQ(s.rows[1].success_rate[0].n, 0);
  const std::string md = results_markdown(s, "");
  EXPECT_NE(md.find("| r | 0 | — |"), std::string::npos) << md;
}

TEST(EvalTables, ErrorsCountAsFailuresAndOtherThresholdsAreRejected) {
  std::vector<EpisodeRecord> recs = two_seeds();
  recs[0].error = "boom";
  recs[0].success = {0, 0, 0};
  const std::vector<RowSpec> rows{{"objects-5", "expert", "e", ""}};
  const EvalSummary s = summarize(recs, rows, kRadii, 0, "none", "t");
  EXPECT_EQ(s.rows[0].errors, 1);
  EXPECT_DOUBLE_EQ(s.rows[0].seeds[0].success_rate[0], 0);
  recs[1].thresholds = {0.005, 0.01};
  recs[1].success = {0, 1};
  EXPECT_THROW(summarize(recs, rows, kRadii, 0, "none", "t"), Error);
}

TEST(EvalTables, FilesCarryTheNumbersAndThePapersRows) {
  const std::vector<RowSpec> rows{{"objects-5", "expert", "Model-based expert", "expert"},
                                  {"objects-5", "heuristic", "Heuristic", "heuristic"}};
  const EvalSummary s = summarize(two_seeds(), rows, kRadii, 0, "table1", "Table I");
  const std::string md = results_markdown(s, "preamble text");
  EXPECT_NE(md.find("# Table I"), std::string::npos);
  EXPECT_NE(md.find("preamble text"), std::string::npos);
  // 3 of 8 episodes at 5 mm: Wilson's 95% interval [13.68%, 69.43%] beside the seeds' std.
  EXPECT_NE(md.find("| Model-based expert | 8 | 37.50 ± 17.68 | 13.68 – 69.43 | 6.50 ± 2.12 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("90.67 ± 0.60"), std::string::npos);
  EXPECT_NE(md.find("68.20 ± 0.79"), std::string::npos);
  EXPECT_NE(md.find("Success 1 cm (%)"), std::string::npos);

  const std::string csv = results_csv(s);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  EXPECT_NE(csv.find("objects-5,expert,Model-based expert,8,0,2,0.375,"), std::string::npos) << csv;
  const std::string js = results_json(s, R"({"nerp_version": "v"})");
  EXPECT_NE(js.find("\"nerp_version\": \"v\""), std::string::npos);
  EXPECT_NE(js.find("\"per_seed\""), std::string::npos);
}

TEST(EvalTables, WilsonIntervalsAgainstKnownValues) {
  // 95/100: [0.888, 0.978] (Wilson 1927; e.g. Brown, Cai & DasGupta 2001).
  const Interval a = wilson_interval(95, 100);
  EXPECT_NEAR(a.lo, 0.88825, 5e-5);
  EXPECT_NEAR(a.hi, 0.97846, 5e-5);
  const Interval b = wilson_interval(3, 8);
  EXPECT_NEAR(b.lo, 0.13684, 5e-5);
  EXPECT_NEAR(b.hi, 0.69426, 5e-5);
  // At the ends it stays inside [0, 1] and is not degenerate (unlike the normal approximation).
  const Interval none = wilson_interval(0, 10), all = wilson_interval(10, 10);
  EXPECT_DOUBLE_EQ(none.lo, 0);
  EXPECT_NEAR(none.hi, 0.27753, 5e-5);
  EXPECT_NEAR(all.lo, 0.72247, 5e-5);
  EXPECT_LE(all.hi, 1.0);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
  // More episodes, a narrower interval around the same rate.
  const Interval many = wilson_interval(950, 1000);
  EXPECT_GT(many.lo, a.lo);
  EXPECT_LT(many.hi, a.hi);
  const Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.lo, 0);
  EXPECT_EQ(empty.hi, 1);
  EXPECT_THROW(wilson_interval(3, 2), Error);
  EXPECT_THROW(wilson_interval(-1, 2), Error);
}

TEST(EvalTables, RowsPoolEpisodeCountsForTheIntervalAndReportTheMoveBound) {
  std::vector<EpisodeRecord> recs = two_seeds();
  // Bounds for the expert's episodes: the 5 mm successes took 5 (bound 5), 7 (bound 6) and 9
  // (bound 6) steps; one failure has a bound too, one record is old (no bound).
  const int bound[] = {5, 6, 6, 7, 6, 6, -1, 7};
  for (int k = 0; k < 8; ++k) recs[static_cast<std::size_t>(k)].min_moves = bound[k];
  const std::vector<RowSpec> rows{{"objects-5", "expert", "Model-based expert", "expert"}};
  const EvalSummary s = summarize(recs, rows, kRadii, 0, "table1", "Table I");
  const ResultRow& r = s.rows[0];
  EXPECT_EQ(r.successes, (std::vector<int>{3, 4, 5}));  // pooled over both seeds
  EXPECT_NEAR(r.wilson[0].lo, wilson_interval(3, 8).lo, 1e-15);
  EXPECT_NEAR(r.wilson[2].hi, wilson_interval(5, 8).hi, 1e-15);
  EXPECT_EQ(r.min_moves.n, 7);
  EXPECT_NEAR(r.min_moves.mean, (5 + 6 + 6 + 7 + 6 + 6 + 7) / 7.0, 1e-12);
  // Successes: problem 0 seed 1 (5 / 5), seed 2 problems 0 and 1 (7 / 6, 9 / 6).
  EXPECT_EQ(r.steps_over_bound.n, 3);
  EXPECT_NEAR(r.steps_over_bound.mean, (1.0 + 7.0 / 6 + 9.0 / 6) / 3, 1e-12);
  EXPECT_EQ(r.successes_at_bound, 1);
  const std::string md = results_markdown(s, "");
  EXPECT_NE(md.find("| Model-based expert | 6.14 | 1.222 | 1 of 3 |"), std::string::npos) << md;
  const std::string js = results_json(s, "");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["rows"][0]["success_rate"][0]["successes"], 3);
  EXPECT_NEAR(j["rows"][0]["success_rate"][0]["wilson95"][0].get<double>(), 0.13684, 5e-5);
  EXPECT_EQ(j["rows"][0]["successes_at_min_moves"], 1);
  EXPECT_NE(results_csv(s).find(",3,0.136844,0.694258,6.14286,1.22222,1\n"), std::string::npos)
      << results_csv(s);
  // Old logs without bounds: no table of them.
  EXPECT_EQ(results_markdown(summarize(two_seeds(), rows, kRadii, 0, "table1", "T"), "")
                .find("Steps against the optimum"),
            std::string::npos);
}

TEST(EvalTables, PaperTablesTwoAndThree) {
  ASSERT_TRUE(paper_row("table2", "8").has_value());
  EXPECT_DOUBLE_EQ(paper_row("table2", "8")->steps_mean, 10.72);
  EXPECT_FALSE(paper_row("table2", "2").has_value());  // not in the paper
  EXPECT_DOUBLE_EQ(paper_row("table3", "no_goal")->success_mean, 48.21);
  EXPECT_FALSE(paper_row("unseen", "nerp").has_value());
}

TEST(EvalTables, ExecutionFailuresAreBrokenDownByMode) {
  std::vector<EpisodeRecord> recs = two_seeds();
  // expert seed 1: two failed executions (drop, no grasp), seed 2: one (drop).
  recs[0].failed_executions = 2;
  recs[0].failure_modes = {{"drop", 1}, {"no grasp", 1}};
  recs[5].failed_executions = 1;
  recs[5].failure_modes = {{"drop", 1}};
  // heuristic: an old record with a failure but no modes, and one with a placement failure.
  recs[8].failed_executions = 2;
  EpisodeRecord h2 = rec("heuristic", 2, 0, {0, 0, 0}, 10, 0.3);
  h2.failed_executions = 1;
  h2.failure_modes = {{"placement", 1}};
  recs.push_back(h2);
  const std::vector<RowSpec> rows{{"objects-5", "expert", "Expert", "expert"},
                                  {"objects-5", "heuristic", "Heuristic", "heuristic"}};
  const EvalSummary s = summarize(recs, rows, kRadii, 0, "table1", "t");
  EXPECT_EQ(s.rows[0].failed_executions, 3);
  EXPECT_EQ(s.rows[0].failure_modes.at("drop"), 2);
  EXPECT_EQ(s.rows[0].failure_modes.at("no grasp"), 1);
  EXPECT_EQ(s.rows[1].failed_executions, 3);
  EXPECT_EQ(failure_count(s.rows[1], "placement"), 1);
  EXPECT_EQ(failure_count(s.rows[1], "unrecorded"), 2);  // the old record's
  EXPECT_EQ(failure_count(s.rows[0], "unrecorded"), 0);
  EXPECT_EQ(failure_count(s.rows[0], "timeout"), 0);
  EXPECT_EQ(failure_mode_columns(s),
            (std::vector<std::string>{"drop", "no grasp", "placement", "unrecorded"}));

  const std::string md = results_markdown(s, "");
  const std::size_t table = md.find("Execution failures");
  ASSERT_NE(table, std::string::npos) << md;
  EXPECT_NE(md.find("| Method | Episodes | Failed executions | drop | no grasp | placement | "
                    "unrecorded |",
                    table),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Expert | 8 | 3 | 2 | 1 | 0 | 0 |", table), std::string::npos) << md;
  EXPECT_NE(md.find("| Heuristic | 2 | 3 | 0 | 0 | 1 | 2 |", table), std::string::npos) << md;

  const std::string csv = results_csv(s);
  EXPECT_NE(csv.find(",failure_modes,"), std::string::npos);
  EXPECT_NE(csv.find(",3,drop:2;no grasp:1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",3,placement:1;unrecorded:2,"), std::string::npos) << csv;

  const nlohmann::json j = nlohmann::json::parse(results_json(s, "{}"));
  EXPECT_EQ(j["rows"][0]["failure_modes"]["drop"], 2);
  EXPECT_EQ(j["rows"][1]["failure_modes"]["unrecorded"], 2);
}

TEST(EvalTables, NoFailuresNoFailureTable) {
  const std::vector<RowSpec> rows{{"objects-5", "expert", "Expert", "expert"}};
  const EvalSummary s = summarize(two_seeds(), rows, kRadii, 0, "table1", "t");
  EXPECT_TRUE(failure_mode_columns(s).empty());
  EXPECT_EQ(results_markdown(s, "").find("Execution failures"), std::string::npos);
}

}  // namespace
}  // namespace nerp::plan
