#pragma once
// Evaluation metrics (docs/design.md §11) from episode records, and the result files.
//
// Per (problem set, method) row and per evaluation seed: success rate at every radius (share
// of the seed's episodes), planning steps and final error over the episodes successful at the
// primary radius (5 mm), planning time per decision (all decisions). Each row then reports the
// mean and the sample standard deviation of those per-seed numbers over the seeds; the spread
// of steps and final error over the successful episodes themselves (all seeds pooled) is kept
// too, since the paper's "±" on steps looks like that spread. Episodes that threw count as
// failures and are reported.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plan/eval_record.h"

namespace nerp::plan {

struct MeanStd {
  double mean = 0, std = 0;  // std: sample standard deviation (n - 1), 0 for one value
  int n = 0;                 // values aggregated; 0: undefined (no value)
};
// requires nothing; NaN values are skipped.
MeanStd mean_std(const std::vector<double>& values);

struct PaperRow {                    // one row of the paper's table: mean and ± as printed
  double success_mean, success_std;  // percent
  double steps_mean, steps_std;
  double error_mean, error_std;
};
// The paper's numbers for `table` (table1 | table2 | table3) and row key (table1/3: expert,
// nerp, heuristic, random, no_dropout, no_selector, no_goal; table2: the object count).
std::optional<PaperRow> paper_row(const std::string& table, const std::string& key);

struct SeedMetrics {
  std::uint64_t seed = 0;
  int episodes = 0, errors = 0;
  std::vector<double> success_rate;   // per threshold, in [0, 1]
  int successes = 0;                  // at the primary threshold
  double steps = 0, final_error = 0;  // means over those successes; NaN when there are none
  double decision_seconds = 0;        // mean over every decision; NaN without decisions
  int decisions = 0;
};

struct RowSpec {  // which rows, in which order, and what to print beside them
  std::string problem_set, method, label, paper_key;
};

struct ResultRow {
  RowSpec spec;
  int episodes = 0, errors = 0, out_of_budget = 0, failed_executions = 0;
  // Failed executions by ExecutionResult::mode, summed over the row's episodes. Records from
  // logs older than the modes have none: failed_executions minus this map's total.
  std::map<std::string, int> failure_modes;
  std::vector<SeedMetrics> seeds;                // ascending seed
  std::vector<MeanStd> success_rate;             // per threshold, over seeds, in [0, 1]
  MeanStd steps, final_error, decision_seconds;  // over seeds
  MeanStd steps_spread, error_spread;            // over the successful episodes of all seeds
  std::optional<PaperRow> paper;
};

struct EvalSummary {
  std::string table = "none", title;
  std::vector<double> thresholds;
  int primary = 0;
  std::vector<ResultRow> rows;
};

// requires: every record's thresholds equal `thresholds` (throws nerp::Error naming the
//           record otherwise), 0 <= primary < thresholds.size().
// ensures: one row per spec, in order (rows without records have episodes = 0); records of
//          other sets/methods are ignored.
EvalSummary summarize(const std::vector<EpisodeRecord>& records, const std::vector<RowSpec>& rows,
                      const std::vector<double>& thresholds, int primary, const std::string& table,
                      const std::string& title);

// Writers. `meta` is a JSON object (version, seeds, config, ...) stored in results.json.
std::string results_json(const EvalSummary& s, const std::string& meta_json);
std::string results_csv(const EvalSummary& s);
// A Markdown table shaped like the paper's (success at the primary radius, steps, final error),
// the other radii and the time per decision beside it, and the paper's numbers where defined;
// then, when any row had failed executions, an "Execution failures" table: per row the failed
// executions and their count per mode (one column per mode seen, "unrecorded" for old logs).
// results_json carries the modes per row ("failure_modes"), results_csv as one field
// "mode:count;...".
std::string results_markdown(const EvalSummary& s, const std::string& preamble);
// The failure modes seen in any row, sorted; "unrecorded" last when some row has failures
// without a mode (older logs).
std::vector<std::string> failure_mode_columns(const EvalSummary& s);
// A row's count for one of failure_mode_columns (the "unrecorded" rest included).
int failure_count(const ResultRow& r, const std::string& mode);

}  // namespace nerp::plan
