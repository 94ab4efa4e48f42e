#include "plan/eval_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace nerp::plan {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Failed executions recorded without a mode (logs from before the modes existed).
const char* const kUnrecorded = "unrecorded";

double mean_of(const std::vector<double>& v) {
  const MeanStd m = mean_std(v);
  return m.n > 0 ? m.mean : kNaN;
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// "12.34 ± 0.56" (scale multiplies both), "—" when undefined.
std::string pm(const MeanStd& m, const char* f, double scale = 1) {
  if (m.n == 0) return "—";
  return fmt(f, m.mean * scale) + " ± " + fmt(f, m.std * scale);
}

std::string radius_name(double metres) {
  if (metres < 0.01 - 1e-12) return fmt("%g mm", metres * 1000);
  return fmt("%g cm", metres * 100);
}

json ms_json(const MeanStd& m) {
  return {{"mean", m.n ? json(m.mean) : json()}, {"std", m.n ? json(m.std) : json()}, {"n", m.n}};
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  return fmt("%.6g", v);
}

}  // namespace

MeanStd mean_std(const std::vector<double>& values) {
  MeanStd m;
  double sum = 0;
  for (const double v : values)
    if (!std::isnan(v)) sum += v, ++m.n;
  if (m.n == 0) return m;
  m.mean = sum / m.n;
  if (m.n > 1) {
    double ss = 0;
    for (const double v : values)
      if (!std::isnan(v)) ss += (v - m.mean) * (v - m.mean);
    m.std = std::sqrt(ss / (m.n - 1));
  }
  return m;
}

Interval wilson_interval(int successes, int trials, double z) {
  NERP_CHECK(trials >= 0 && successes >= 0 && successes <= trials && z > 0,
             "wilson_interval: " + std::to_string(successes) + " successes of " +
                 std::to_string(trials) + " trials");
  if (trials == 0) return {};
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  // Clamped: at p = 0 or 1 rounding may step a hair outside [0, 1].
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::optional<PaperRow> paper_row(const std::string& table, const std::string& key) {
  // Tables I-III of the paper, as printed (success in percent, final error as printed).
  static const std::map<std::string, std::map<std::string, PaperRow>> rows = {
      {"table1",
       {{"expert", {90.67, 0.60, 8.41, 2.61, 0.0, 0.0}},
        {"nerp", {94.56, 0.73, 7.01, 2.10, 0.019, 0.013}},
        {"heuristic", {68.20, 0.79, 13.60, 5.99, 0.023, 0.017}},
        {"random", {59.23, 1.32, 42.80, 60.63, 0.019, 0.011}}}},
      {"table2",
       {{"3", {98.25, 0.57, 4.58, 0.82, 0.039, 0.036}},
        {"4", {97.60, 1.20, 5.70, 1.38, 0.027, 0.025}},
        {"5", {94.56, 0.73, 7.01, 2.10, 0.019, 0.013}},  // Table I's NeRP row
        {"6", {98.09, 0.40, 8.69, 2.15, 0.013, 0.013}},
        {"7", {90.62, 1.03, 9.47, 2.23, 0.011, 0.008}},
        {"8", {87.50, 2.50, 10.72, 2.08, 0.010, 0.008}}}},
      {"table3",
       {{"nerp", {94.56, 0.73, 7.01, 2.10, 0.019, 0.013}},
        {"no_dropout", {36.87, 0.24, 8.23, 3.07, 0.019, 0.012}},
        {"no_selector", {30.12, 1.10, 11.82, 3.30, 0.025, 0.021}},
        {"no_goal", {48.21, 0.68, 14.84, 1.14, 0.016, 0.010}}}},
  };
  const auto t = rows.find(table);
  if (t == rows.end()) return std::nullopt;
  const auto r = t->second.find(key);
  if (r == t->second.end()) return std::nullopt;
  return r->second;
}

namespace {

using SeedEpisodes = std::map<std::uint64_t, std::vector<const EpisodeRecord*>>;

// The episodes of one row (its problem set and method), by seed. Every one must have been
// recorded with the table's thresholds, or the success columns would mix definitions.
SeedEpisodes episodes_by_seed(const std::vector<EpisodeRecord>& records, const RowSpec& spec,
                              const std::vector<double>& thresholds) {
  SeedEpisodes by_seed;
  for (const EpisodeRecord& r : records) {
    if (r.problem_set != spec.problem_set || r.method != spec.method) continue;
    NERP_CHECK(r.thresholds == thresholds, "summarize: episode (" + r.problem_set + ", " +
                                               r.method + ", seed " + std::to_string(r.seed) +
                                               ", problem " + std::to_string(r.problem) +
                                               ") was recorded with other success thresholds");
    by_seed[r.seed].push_back(&r);
  }
  return by_seed;
}

// Samples pooled over a row's seeds: per-episode ones (steps, error of successes; bounds) and
// one value per seed (success rate at each threshold, mean steps, error, decision time).
struct RowPools {
  std::vector<double> steps, error, bounds, over_bound;
  std::vector<std::vector<double>> rate;  // [threshold][seed]
  std::vector<double> seed_steps, seed_error, seed_time;
};

// One seed's metrics (steps and error over the episodes solved at the primary threshold); adds
// its counts to `row` and its samples to `pools`.
SeedMetrics seed_metrics(std::uint64_t seed, const std::vector<const EpisodeRecord*>& eps,
                         int primary, ResultRow& row, RowPools& pools) {
  const std::size_t T = pools.rate.size();
  SeedMetrics m;
  m.seed = seed;
  m.episodes = static_cast<int>(eps.size());
  std::vector<int> wins(T, 0);
  std::vector<double> steps, error, times;
  for (const EpisodeRecord* e : eps) {
    m.errors += e->error.empty() ? 0 : 1;
    row.out_of_budget += e->out_of_budget ? 1 : 0;
    row.failed_executions += e->failed_executions;
    for (const auto& [mode, n] : e->failure_modes) row.failure_modes[mode] += n;
    for (std::size_t k = 0; k < T; ++k) wins[k] += e->success[k] ? 1 : 0;
    times.insert(times.end(), e->decision_seconds.begin(), e->decision_seconds.end());
    if (e->min_moves >= 0) pools.bounds.push_back(e->min_moves);
    if (!e->success[static_cast<std::size_t>(primary)]) continue;
    steps.push_back(e->actions);
    error.push_back(e->final_error);
    if (e->min_moves > 0) {
      pools.over_bound.push_back(static_cast<double>(e->actions) / e->min_moves);
      row.successes_at_bound += e->actions <= e->min_moves ? 1 : 0;
    }
  }
  for (std::size_t k = 0; k < T; ++k) {
    m.success_rate.push_back(static_cast<double>(wins[k]) / m.episodes);
    pools.rate[k].push_back(m.success_rate.back());
    row.successes[k] += wins[k];
  }
  m.successes = static_cast<int>(steps.size());
  m.steps = mean_of(steps);
  m.final_error = mean_of(error);
  m.decision_seconds = mean_of(times);
  m.decisions = static_cast<int>(times.size());
  pools.seed_steps.push_back(m.steps);
  pools.seed_error.push_back(m.final_error);
  pools.seed_time.push_back(m.decision_seconds);
  pools.steps.insert(pools.steps.end(), steps.begin(), steps.end());
  pools.error.insert(pools.error.end(), error.begin(), error.end());
  return m;
}

ResultRow summarize_row(const std::vector<EpisodeRecord>& records, const RowSpec& spec,
                        const std::vector<double>& thresholds, int primary,
                        const std::string& table) {
  const std::size_t T = thresholds.size();
  ResultRow row;
  row.spec = spec;
  row.paper = paper_row(table, spec.paper_key);
  row.successes.assign(T, 0);
  RowPools pools;
  pools.rate.resize(T);
  for (const auto& [seed, eps] : episodes_by_seed(records, spec, thresholds)) {
    SeedMetrics m = seed_metrics(seed, eps, primary, row, pools);
    row.episodes += m.episodes;
    row.errors += m.errors;
    row.seeds.push_back(std::move(m));
  }
  for (std::size_t k = 0; k < T; ++k) {
    row.success_rate.push_back(mean_std(pools.rate[k]));
    row.wilson.push_back(wilson_interval(row.successes[k], row.episodes));
  }
  row.min_moves = mean_std(pools.bounds);
  row.steps_over_bound = mean_std(pools.over_bound);
  row.steps = mean_std(pools.seed_steps);
  row.final_error = mean_std(pools.seed_error);
  row.decision_seconds = mean_std(pools.seed_time);
  row.steps_spread = mean_std(pools.steps);
  row.error_spread = mean_std(pools.error);
  return row;
}

}  // namespace

EvalSummary summarize(const std::vector<EpisodeRecord>& records, const std::vector<RowSpec>& specs,
                      const std::vector<double>& thresholds, int primary, const std::string& table,
                      const std::string& title) {
  NERP_CHECK(primary >= 0 && primary < static_cast<int>(thresholds.size()),
             "summarize: primary threshold index " + std::to_string(primary) + " out of range");
  EvalSummary out;
  out.table = table;
  out.title = title;
  out.thresholds = thresholds;
  out.primary = primary;
  for (const RowSpec& spec : specs)
    out.rows.push_back(summarize_row(records, spec, thresholds, primary, table));
  return out;
}

std::string results_json(const EvalSummary& s, const std::string& meta_json) {
  json j;
  j["meta"] = meta_json.empty() ? json::object() : json::parse(meta_json);
  j["table"] = s.table;
  j["title"] = s.title;
  j["thresholds"] = s.thresholds;
  j["primary_threshold"] = s.thresholds[static_cast<std::size_t>(s.primary)];
  j["rows"] = json::array();
  for (const ResultRow& r : s.rows) {
    json row;
    row["problem_set"] = r.spec.problem_set;
    row["method"] = r.spec.method;
    row["label"] = r.spec.label;
    row["episodes"] = r.episodes;
    row["errors"] = r.errors;
    row["out_of_budget"] = r.out_of_budget;
    row["failed_executions"] = r.failed_executions;
    row["failure_modes"] = json::object();
    for (const auto& [mode, n] : r.failure_modes) row["failure_modes"][mode] = n;
    if (const int rest = failure_count(r, kUnrecorded); rest > 0)
      row["failure_modes"][kUnrecorded] = rest;
    row["success_rate"] = json::array();
    for (std::size_t k = 0; k < s.thresholds.size(); ++k) {
      json x = ms_json(r.success_rate[k]);
      x["threshold"] = s.thresholds[k];
      x["successes"] = r.successes[k];
      x["wilson95"] = {r.wilson[k].lo, r.wilson[k].hi};
      row["success_rate"].push_back(x);
    }
    row["steps"] = ms_json(r.steps);
    row["final_error"] = ms_json(r.final_error);
    row["decision_seconds"] = ms_json(r.decision_seconds);
    row["steps_over_episodes"] = ms_json(r.steps_spread);
    row["final_error_over_episodes"] = ms_json(r.error_spread);
    row["min_moves"] = ms_json(r.min_moves);
    row["steps_over_min_moves"] = ms_json(r.steps_over_bound);
    row["successes_at_min_moves"] = r.successes_at_bound;
    row["per_seed"] = json::array();
    for (const SeedMetrics& m : r.seeds)
      row["per_seed"].push_back({{"seed", m.seed},
                                 {"episodes", m.episodes},
                                 {"errors", m.errors},
                                 {"success_rate", m.success_rate},
                                 {"successes", m.successes},
                                 {"steps", m.steps},
                                 {"final_error", m.final_error},
                                 {"decision_seconds", m.decision_seconds},
                                 {"decisions", m.decisions}});
    if (r.paper)
      row["paper"] = {{"success", {r.paper->success_mean, r.paper->success_std}},
                      {"steps", {r.paper->steps_mean, r.paper->steps_std}},
                      {"final_error", {r.paper->error_mean, r.paper->error_std}}};
    j["rows"].push_back(row);
  }
  return j.dump(2) + "\n";
}

std::string results_csv(const EvalSummary& s) {
  std::ostringstream o;
  o << "problem_set,method,label,episodes,errors,seeds";
  for (const double t : s.thresholds)
    o << ",success_" << num(t) << "_mean,success_" << num(t) << "_std";
  o << ",steps_mean,steps_std,steps_episode_std,final_error_mean,final_error_std,"
       "final_error_episode_std,decision_seconds_mean,decision_seconds_std,out_of_budget,"
       "failed_executions,failure_modes,paper_success,paper_steps,paper_final_error,"
       "successes,wilson95_lo,wilson95_hi,min_moves_mean,steps_over_min_moves_mean,"
       "successes_at_min_moves\n";
  for (const ResultRow& r : s.rows) {
    o << csv_field(r.spec.problem_set) << ',' << csv_field(r.spec.method) << ','
      << csv_field(r.spec.label) << ',' << r.episodes << ',' << r.errors << ',' << r.seeds.size();
    auto ms = [&](const MeanStd& m) {
      o << ',' << (m.n ? num(m.mean) : "") << ',' << (m.n ? num(m.std) : "");
    };
    for (const MeanStd& m : r.success_rate) ms(m);
    ms(r.steps);
    o << ',' << (r.steps_spread.n ? num(r.steps_spread.std) : "");
    ms(r.final_error);
    o << ',' << (r.error_spread.n ? num(r.error_spread.std) : "");
    ms(r.decision_seconds);
    o << ',' << r.out_of_budget << ',' << r.failed_executions << ',';
    std::string modes;
    for (const std::string& m : failure_mode_columns(s))
      if (const int n = failure_count(r, m); n > 0)
        modes += (modes.empty() ? "" : ";") + m + ":" + std::to_string(n);
    o << csv_field(modes);
    if (r.paper)
      o << ',' << num(r.paper->success_mean) << ',' << num(r.paper->steps_mean) << ','
        << num(r.paper->error_mean);
    else
      o << ",,,";
    const auto P = static_cast<std::size_t>(s.primary);
    o << ',' << r.successes[P] << ',' << num(r.wilson[P].lo) << ',' << num(r.wilson[P].hi) << ','
      << (r.min_moves.n ? num(r.min_moves.mean) : "") << ','
      << (r.steps_over_bound.n ? num(r.steps_over_bound.mean) : "") << ',' << r.successes_at_bound;
    o << '\n';
  }
  return o.str();
}

std::string results_markdown(const EvalSummary& s, const std::string& preamble) {
  const auto P = static_cast<std::size_t>(s.primary);
  const std::string primary = radius_name(s.thresholds[P]);
  const bool any_paper = std::any_of(s.rows.begin(), s.rows.end(),
                                     [](const ResultRow& r) { return r.paper.has_value(); });
  std::ostringstream o;
  o << "# " << s.title << "\n\n" << preamble;
  if (!preamble.empty() && preamble.back() != '\n') o << '\n';
  o << "\n| Method | Episodes | Success rate " << primary << " (%) ↑ | 95% interval (%) "
    << "| Planning steps ↓ | Final error (m) ↓ |";
  for (std::size_t k = 0; k < s.thresholds.size(); ++k)
    if (k != P) o << " Success " << radius_name(s.thresholds[k]) << " (%) |";
  o << " Steps sd (episodes) | Time / decision (s) |";
  if (any_paper) o << " Paper: success (%) | Paper: steps | Paper: final error |";
  o << "\n|---|---:|---:|---:|---:|---:|";
  for (std::size_t k = 0; k + 1 < s.thresholds.size(); ++k) o << "---:|";
  o << "---:|---:|";
  if (any_paper) o << "---:|---:|---:|";
  o << '\n';
  for (const ResultRow& r : s.rows) {
    o << "| " << r.spec.label << " | " << r.episodes;
    if (r.errors) o << " (" << r.errors << " errors)";
    o << " | " << pm(r.success_rate[P], "%.2f", 100) << " | "
      << (r.episodes ? fmt("%.2f", 100 * r.wilson[P].lo) + " – " + fmt("%.2f", 100 * r.wilson[P].hi)
                     : "—")
      << " | " << pm(r.steps, "%.2f") << " | " << pm(r.final_error, "%.4f") << " |";
    for (std::size_t k = 0; k < s.thresholds.size(); ++k)
      if (k != P) o << ' ' << pm(r.success_rate[k], "%.2f", 100) << " |";
    o << ' ' << (r.steps_spread.n ? fmt("%.2f", r.steps_spread.std) : "—") << " | "
      << pm(r.decision_seconds, "%.3f") << " |";
    if (any_paper) {
      if (r.paper)
        o << ' ' << fmt("%.2f", r.paper->success_mean) << " ± " << fmt("%.2f", r.paper->success_std)
          << " | " << fmt("%.2f", r.paper->steps_mean) << " ± " << fmt("%.2f", r.paper->steps_std)
          << " | " << fmt("%.3f", r.paper->error_mean) << " ± " << fmt("%.3f", r.paper->error_std)
          << " |";
      else
        o << " — | — | — |";
    }
    o << '\n';
  }
  const bool any_bound = std::any_of(s.rows.begin(), s.rows.end(),
                                     [](const ResultRow& r) { return r.min_moves.n > 0; });
  if (any_bound) {
    o << "\nSteps against the optimum: a problem needs at least its objects not at their goal "
         "plus one storage move per cycle of its spot permutation (the lower bound); steps / "
         "bound and how many reach it over the episodes successful at "
      << primary << ":\n\n"
      << "| Method | Lower bound (moves) | Steps / bound | Successes at the bound |\n"
      << "|---|---:|---:|---:|\n";
    for (const ResultRow& r : s.rows)
      o << "| " << r.spec.label << " | " << (r.min_moves.n ? fmt("%.2f", r.min_moves.mean) : "—")
        << " | " << (r.steps_over_bound.n ? fmt("%.3f", r.steps_over_bound.mean) : "—") << " | "
        << r.successes_at_bound << " of " << r.successes[P] << " |\n";
  }
  const std::vector<std::string> modes = failure_mode_columns(s);
  if (!modes.empty()) {
    o << "\nExecution failures (each gave the horizon back), summed over the seeds:\n\n"
      << "| Method | Episodes | Failed executions |";
    for (const std::string& m : modes) o << ' ' << m << " |";
    o << "\n|---|---:|---:|";
    for (std::size_t k = 0; k < modes.size(); ++k) o << "---:|";
    o << '\n';
    for (const ResultRow& r : s.rows) {
      o << "| " << r.spec.label << " | " << r.episodes << " | " << r.failed_executions << " |";
      for (const std::string& m : modes) o << ' ' << failure_count(r, m) << " |";
      o << '\n';
    }
  }
  return o.str();
}

std::vector<std::string> failure_mode_columns(const EvalSummary& s) {
  std::vector<std::string> out;
  bool unrecorded = false;
  for (const ResultRow& r : s.rows) {
    for (const auto& [mode, n] : r.failure_modes)
      if (n > 0 && mode != kUnrecorded && std::find(out.begin(), out.end(), mode) == out.end())
        out.push_back(mode);
    unrecorded = unrecorded || failure_count(r, kUnrecorded) > 0;
  }
  std::sort(out.begin(), out.end());
  if (unrecorded) out.push_back(kUnrecorded);
  return out;
}

int failure_count(const ResultRow& r, const std::string& mode) {
  int recorded = 0;
  for (const auto& [m, n] : r.failure_modes) recorded += n;
  if (mode == kUnrecorded) return std::max(0, r.failed_executions - recorded);
  const auto it = r.failure_modes.find(mode);
  return it == r.failure_modes.end() ? 0 : it->second;
}

}  // namespace nerp::plan
