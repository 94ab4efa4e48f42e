#include "plan/eval_outputs.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/log.h"
#include "plan/eval_chart.h"
#include "plan/eval_tables.h"

namespace nerp::plan::detail {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g mm", metres * 1000);
  return buf;
}

// "teleport", or e.g. "teleport; panda for NeRP (Panda)".
std::string executors_used(const EvalConfig& c) {
  std::string panda;
  for (const MethodSpec& m : c.methods)
    if (m.executor == "panda") panda += (panda.empty() ? "" : ", ") + m.label;
  return panda.empty() ? "teleport" : "teleport; panda for " + panda;
}

// "Throughput: this call ran 80 episodes in 72.8 s on 2 workers (1.10 episodes/s); mean
// episode wall time (one worker, all recorded episodes): objects-5 1.81 s."
std::string throughput(const EvalConfig& c, const EvalReport& rep,
                       const std::vector<EpisodeRecord>& records, int jobs) {
  char buf[256];
  std::string out;
  if (rep.episodes_run > 0 && rep.seconds > 0) {
    const int workers = jobs * rep.ranks;
    std::string how;  // "", or " (2 MPI ranks x 1)"
    if (rep.ranks > 1)
      how = " (" + std::to_string(rep.ranks) + " MPI ranks x " + std::to_string(jobs) + ")";
    std::snprintf(buf, sizeof buf,
                  "Throughput: this call ran %lld episodes in %.1f s on %d worker%s%s (%.2f "
                  "episodes/s)",
                  static_cast<long long>(rep.episodes_run), rep.seconds, workers,
                  workers == 1 ? "" : "s", how.c_str(),
                  static_cast<double>(rep.episodes_run) / rep.seconds);
    out = buf;
  }
  std::string per_set;
  for (const ProblemSetSpec& set : c.problem_sets) {
    double total = 0;
    int n = 0;
    for (const EpisodeRecord& r : records)
      if (r.problem_set == set.name) total += r.seconds, ++n;
    if (n == 0) continue;
    std::snprintf(buf, sizeof buf, "%s%s %.2f s", per_set.empty() ? "" : ", ", set.name.c_str(),
                  total / n);
    per_set += buf;
  }
  if (!per_set.empty())
    out += (out.empty() ? "Mean" : "; mean") +
           std::string(" episode wall time (one worker, all recorded episodes): ") + per_set;
  return out.empty() ? out : out + ".\n";
}

std::string preamble(const EvalConfig& c, const EvalReport& rep,
                     const std::vector<sim::DatasetManifest>& manifests,
                     const std::vector<EpisodeRecord>& records, int jobs) {
  std::string seeds;
  for (const std::uint64_t s : c.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
  std::string sets;
  for (std::size_t k = 0; k < c.problem_sets.size(); ++k)
    sets += (k ? "; " : "") + c.problem_sets[k].name + " (`" + c.problem_sets[k].data +
            "`, datagen seed " + std::to_string(manifests[k].seed) + ", " +
            std::to_string(manifests[k].num_objects) + " objects)";
  const double primary = c.episode.thresholds[static_cast<std::size_t>(c.primary_threshold)];
  std::string out = std::to_string(c.problems) + " problems per set x " +
                    std::to_string(c.seeds.size()) + " evaluation seeds (" + seeds + "), `" +
                    c.file + "`, " + version_string() + ". Problem sets: " + sets + ".\n\n";
  out +=
      "Success: every object's true centre within the radius of its target at the end of the "
      "episode (executor: " +
      executors_used(c) +
      "). Planning steps (actions attempted) and final error (mean "
      "distance of the objects to their targets, metres) over the episodes successful at " +
      mm(primary) +
      "; ± is the standard deviation over the seeds (Steps sd (episodes): over the "
      "successful episodes, as the paper's ± on steps appears to be); the 95% interval is "
      "Wilson's, from the successful episodes of all seeds pooled, and is the one to judge a "
      "difference between rows by. Time per decision includes perception.\n";
  if (const std::string t = throughput(c, rep, records, jobs); !t.empty()) out += "\n" + t;
  if (rep.episodes_reused + rep.episodes_run < rep.episodes_total)
    out += "\n**Incomplete:** " + std::to_string(rep.episodes_reused + rep.episodes_run) + " of " +
           std::to_string(rep.episodes_total) +
           " episodes recorded; rerun with --resume to finish.\n";
  // Only after an explicit --allow-version-change can a folder hold several.
  std::map<std::string, int> builds;
  for (const EpisodeRecord& r : records)
    builds[r.nerp_version.empty() ? "unrecorded" : r.nerp_version] += 1;
  if (builds.size() > 1) {
    out += "\n**Mixed builds:** the episodes come from";
    for (const auto& [v, n] : builds) out += " " + v + " (" + std::to_string(n) + ")";
    out += "; see eval.json `changes`.\n";
  }
  return out;
}

json eval_meta(const EvalConfig& c, const EvalReport& rep,
               const std::vector<sim::DatasetManifest>& manifests,
               const std::vector<std::vector<EvalProblem>>& problems, int jobs) {
  json meta;
  meta["nerp_version"] = version_string();
  meta["config_file"] = c.file;
  meta["config"] = c.resolved;
  meta["seeds"] = c.seeds;
  meta["problems"] = c.problems;
  meta["jobs"] = jobs;  // worker threads per rank
  meta["ranks"] = rep.ranks;
  meta["episodes_total"] = rep.episodes_total;
  meta["episodes_recorded"] = rep.episodes_reused + rep.episodes_run;
  meta["complete"] = !rep.interrupted;
  meta["seconds_this_run"] = rep.seconds;
  meta["problem_sets"] = json::array();
  for (std::size_t s = 0; s < c.problem_sets.size(); ++s)
    meta["problem_sets"].push_back(
        {{"name", c.problem_sets[s].name},
         {"data", c.problem_sets[s].data},
         {"datagen_seed", manifests[s].seed},
         {"split", c.problem_sets[s].split.empty() ? plan::manifest_split(manifests[s])
                                                   : c.problem_sets[s].split},
         {"datagen_version", manifests[s].nerp_version},
         {"num_objects", manifests[s].num_objects},
         {"first_problem", problems[s].front().index},
         {"last_problem", problems[s].back().index}});
  return meta;
}

}  // namespace

void write_eval_outputs(const EvalConfig& c, const EvalReport& rep,
                        const std::vector<sim::DatasetManifest>& manifests,
                        const std::vector<std::vector<EvalProblem>>& problems,
                        const std::vector<EpisodeRecord>& records, int jobs,
                        const std::string& out_dir) {
  const json meta = eval_meta(c, rep, manifests, problems, jobs);
  const fs::path dir(out_dir);
  atomic_write((dir / "results.json").string(), results_json(rep.summary, meta.dump()));
  atomic_write((dir / "results.csv").string(), results_csv(rep.summary));
  atomic_write((dir / "results.md").string(),
               results_markdown(rep.summary, preamble(c, rep, manifests, records, jobs)));
  write_results_chart(rep.summary, (dir / "results.png").string());
}

}  // namespace nerp::plan::detail
