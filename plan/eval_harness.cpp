#include "plan/eval_harness.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/atomic_file.h"
#include "core/distributed.h"
#include "core/error.h"
#include "core/folder_lock.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "core/work_queue.h"
#include "plan/eval_outputs.h"
#include "plan/model_bundle.h"
#include "plan/nerp_planner.h"
#include "plan/panda_executor.h"
#include "plan/teleport_executor.h"
#include "sim/dataset_reader.h"
#include "sim/sha256.h"

namespace nerp::plan {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// How to make the set's folder: its datagen command when that writes this folder; a set pointed
// elsewhere (problem_sets.NAME.data=...) gets the command for its own folder instead.
std::string datagen_advice(const ProblemSetSpec& set) {
  if (set.datagen.empty() || set.datagen.find("--out " + set.data) != std::string::npos)
    return set.datagen;
  return "nerp datagen --config CONFIG --out " + set.data + " (problem_sets." + set.name +
         ".datagen makes another folder: " + set.datagen + ")";
}

}  // namespace

std::vector<EvalProblem> load_problem_set(const ProblemSetSpec& set, std::int64_t count) {
  const fs::path manifest = fs::path(set.data) / "manifest.json";
  if (!fs::exists(manifest)) {
    std::string msg = set.data + ": no dataset here (problem set '" + set.name + "'";
    msg += fs::exists(fs::path(set.data) / "progress.json") ? ", datagen did not finish)" : ")";
    if (!set.datagen.empty()) msg += "; make it with:\n  " + datagen_advice(set);
    throw Error(msg);
  }
  sim::DatasetReader reader(set.data);
  // The advice must be a value `problems` accepts (>= 1): an empty set gets none.
  NERP_CHECK(reader.size() >= count,
             set.data + ": holds " + std::to_string(reader.size()) +
                 " problems, the evaluation asks for " + std::to_string(count) + " (" +
                 (reader.size() > 0 ? "set problems=" + std::to_string(reader.size()) + " or "
                                    : std::string()) +
                 "make a larger set" + (set.datagen.empty() ? "" : ": " + datagen_advice(set)) +
                 ")");
  std::vector<EvalProblem> out;
  out.reserve(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    sim::Problem p = reader.load(i);
    NERP_CHECK(!p.observations.empty(),
               set.data + ": problem " + std::to_string(p.index) + " has no observations");
    EvalProblem e;
    e.index = p.index;
    e.scene = std::move(p.scene);
    e.camera_pose = p.observations.front().camera_pose;
    e.min_moves = sim::min_moves_lower_bound(sim::target_spot_owners(e.scene));
    out.push_back(std::move(e));
  }
  return out;
}

namespace {

// Whether instantiate() gives the method the pair collision model its `collision` names.
bool uses_collision_model(const MethodSpec& m) {
  return m.kind == PolicyKind::kHeuristic || m.kind == PolicyKind::kRandom ||
         (m.kind == PolicyKind::kNerp && m.planner.collision == CollisionMode::kNet);
}

}  // namespace

std::string method_model_hash(const MethodSpec& m) {
  std::string listing;
  if (m.kind == PolicyKind::kNerp) listing += "core " + model_folder_hash(m.model) + "\n";
  if (!uses_collision_model(m) || m.collision == "none")
    listing += "collision none\n";
  else if (m.collision == "geometric")
    listing += "collision geometric " + std::to_string(m.geometric_gap) + "\n";
  else
    listing += "collision " + model_folder_hash(m.collision) + "\n";
  sim::Sha256 h;
  h.update(listing.data(), listing.size());
  return h.hex_digest();
}

std::vector<std::string> provenance_differences(const std::string& eval_json,
                                                const std::vector<EpisodeRecord>& records,
                                                const Provenance& now) {
  std::vector<std::string> out;
  const json had = eval_json.empty() ? json::object() : json::parse(eval_json, nullptr, false);
  if (had.is_object() && !had.empty()) {
    // Folders from before provenance have only the creating build's nerp_version.
    const json prov = had.value("provenance", json::object());
    const std::string version =
        prov.value("nerp_version", had.value("nerp_version", std::string("unrecorded")));
    if (version != now.nerp_version)
      out.push_back("nerp version: recorded '" + version + "', this build '" + now.nerp_version +
                    "'");
    const json models = prov.value("models", json());
    if (!records.empty() && !models.is_object())
      out.push_back("model hashes: not recorded (a folder from before they were)");
    if (models.is_object())
      for (const auto& [method, hash] : now.model_hashes)
        if (models.contains(method) && models[method].get<std::string>() != hash)
          out.push_back("models of method " + method + ": recorded " +
                        models[method].get<std::string>().substr(0, 12) + ", now " +
                        hash.substr(0, 12));
  }
  // The records themselves (episodes copied in from another folder carry their own).
  std::map<std::string, int> other_version, other_models;
  for (const EpisodeRecord& r : records) {
    const auto h = now.model_hashes.find(r.method);
    if (h == now.model_hashes.end()) continue;
    if (!r.nerp_version.empty() && r.nerp_version != now.nerp_version)
      other_version[r.nerp_version] += 1;
    if (!r.model_hash.empty() && r.model_hash != h->second) other_models[r.method] += 1;
  }
  for (const auto& [v, n] : other_version)
    out.push_back(std::to_string(n) + " recorded episodes made by '" + v + "'");
  for (const auto& [m, n] : other_models)
    out.push_back(std::to_string(n) + " recorded episodes of method " + m +
                  " made with other model files");
  return out;
}

void check_model_folders(const EvalConfig& c) {
  for (const MethodSpec& m : c.methods) {
    const std::string key = where(c.file, "methods." + m.name);
    if (m.kind == PolicyKind::kNerp && !fs::is_directory(m.model))
      throw Error(key + ".model: " + m.model + ": no such model folder" +
                  (m.train.empty() ? std::string(" (a nerp train run or nerp export folder)")
                                   : "; make it with:\n  " + m.train));
    if (uses_collision_model(m) && m.collision != "none" && m.collision != "geometric" &&
        !fs::is_directory(m.collision))
      throw Error(key + ".collision: " + m.collision +
                  ": no such collision-net folder (a run or export folder, geometric or none)");
  }
}

std::string manifest_split(const sim::DatasetManifest& manifest) {
  if (manifest.config.empty()) return "";
  const Config c = Config::parse(manifest.config, "manifest config");
  return c.has("split") ? c.get_string("split", "") : "";
}

void check_splits(const EvalConfig& c, const std::vector<sim::DatasetManifest>& manifests) {
  NERP_CHECK(manifests.size() == c.problem_sets.size(),
             "check_splits: " + std::to_string(manifests.size()) + " manifests for " +
                 std::to_string(c.problem_sets.size()) + " problem sets");
  std::vector<std::string> split;
  for (std::size_t k = 0; k < manifests.size(); ++k) {
    const ProblemSetSpec& s = c.problem_sets[k];
    const std::string recorded = manifest_split(manifests[k]);
    NERP_CHECK(s.split.empty() || recorded.empty() || s.split == recorded,
               where(c.file, "problem_sets." + s.name + ".split") + ": '" + s.split + "', but " +
                   s.data + " was generated as a " + recorded + " set (its manifest.json)");
    split.push_back(!s.split.empty() ? s.split : !recorded.empty() ? recorded : "test");
  }
  for (std::size_t a = 0; a < manifests.size(); ++a)
    for (std::size_t b = 0; b < manifests.size(); ++b)
      NERP_CHECK(!(split[a] == "validation" && split[b] != "validation" &&
                   manifests[a].seed == manifests[b].seed),
                 c.file + ": problem_sets." + c.problem_sets[a].name + ".data and problem_sets." +
                     c.problem_sets[b].name + ".data: the validation set " +
                     c.problem_sets[a].data + " and the " + split[b] + " set " +
                     c.problem_sets[b].data + " share datagen seed " +
                     std::to_string(manifests[a].seed) +
                     "; make the validation set with configs/datagen-val.yaml (its own seed)");
}

namespace {

class PolicyOnly : public MethodInstance {
 public:
  explicit PolicyOnly(std::unique_ptr<Policy> p) : policy_(std::move(p)) {}
  Policy& policy() override { return *policy_; }

 private:
  std::unique_ptr<Policy> policy_;
};

// A policy with the networks it calls; members are destroyed after the policy.
class PolicyWithNets : public MethodInstance {
 public:
  Policy& policy() override { return *owned; }
  const PairCollisionModel* collision() const override { return pair.get(); }

  LoadedCollisionNet collision_net;
  std::unique_ptr<PairCollisionModel> pair;
  LoadedCoreModel core;
  std::unique_ptr<NerpModelAdapter> adapter;
  std::unique_ptr<Policy> owned;
};

// "none" -> null, "geometric" -> CloudGapPairModel, else a collision-net run folder.
void make_pair_model(const MethodSpec& m, int points, PolicyWithNets& out) {
  if (m.collision == "none") return;
  if (m.collision == "geometric") {
    out.pair = std::make_unique<CloudGapPairModel>(m.geometric_gap);
    return;
  }
  out.collision_net = load_collision_net(m.collision);
  out.pair = std::make_unique<CollisionNetPairModel>(
      *out.collision_net.net, points > 0 ? points : out.collision_net.num_points);
}

}  // namespace

std::unique_ptr<MethodInstance> instantiate(const MethodSpec& m) {
  if (m.kind == PolicyKind::kExpert)
    return std::make_unique<PolicyOnly>(std::make_unique<ExpertPolicy>(m.expert));
  auto out = std::make_unique<PolicyWithNets>();
  switch (m.kind) {
    case PolicyKind::kHeuristic:
      make_pair_model(m, 0, *out);
      out->owned = std::make_unique<HeuristicPolicy>(m.heuristic, out->pair.get());
      break;
    case PolicyKind::kRandom:
      make_pair_model(m, 0, *out);
      out->owned = std::make_unique<RandomRolloutPolicy>(m.random, out->pair.get());
      break;
    case PolicyKind::kNerp:
      if (m.planner.collision == CollisionMode::kNet)
        make_pair_model(m, m.planner.collision_points, *out);
      out->core = load_core_model(m.model);
      out->adapter = std::make_unique<NerpModelAdapter>(*out->core.model);
      out->owned = std::make_unique<NerpPlanner>(m.planner, *out->adapter, out->pair.get());
      break;
    case PolicyKind::kExpert:
      break;
  }
  return out;
}

std::unique_ptr<Executor> make_executor(const EvalConfig& c, const MethodSpec& m,
                                        const MethodInstance& instance) {
  if (m.executor == "panda") return std::make_unique<PandaExecutor>(m.panda, instance.collision());
  NERP_CHECK(m.executor == "teleport",
             c.file + ": methods." + m.name + ".executor: unknown executor '" + m.executor + "'");
  return std::make_unique<TeleportExecutor>(c.teleport);
}

std::vector<RowSpec> row_specs(const EvalConfig& c) {
  std::vector<RowSpec> rows;
  for (const ProblemSetSpec& s : c.problem_sets)
    for (const MethodSpec& m : c.methods) {
      RowSpec r;
      r.problem_set = s.name;
      r.method = m.name;
      r.label = c.problem_sets.size() == 1 ? m.label
                : c.methods.size() == 1    ? s.label
                                           : s.label + " / " + m.label;
      r.paper_key = s.paper.empty() ? m.paper : s.paper;
      rows.push_back(r);
    }
  return rows;
}

namespace {

struct WorkItem {
  std::size_t set, method, problem;
  std::uint64_t seed;
};

// RUN/eval.json: the evaluation a folder holds. A resumed run must have the same fingerprint.
// Reads only; claim_folder() writes it once the inputs are known to be good.
void check_folder(const EvalConfig& c, const EvalOptions& o, std::size_t recorded) {
  const fs::path meta = fs::path(o.out_dir) / "eval.json";
  if (!fs::exists(meta)) {
    NERP_CHECK(recorded == 0, o.out_dir + ": episodes.jsonl without eval.json; use another --out");
    return;
  }
  const json had = json::parse(read_file(meta.string()), nullptr, false);
  NERP_CHECK(!had.is_discarded() && had.contains("fingerprint"),
             meta.string() + ": not an evaluation record (no fingerprint)");
  if (!o.resume)
    throw Error(o.out_dir + ": holds an evaluation already (" + std::to_string(recorded) +
                " episodes recorded); pass --resume to continue it, or use another --out");
  // Normalised: folders written before seeds could change kept them in the fingerprint.
  if (!same_evaluation(had["fingerprint"].get<std::string>(), c.fingerprint))
    throw Error(meta.string() + ": this folder holds an evaluation of another configuration (" +
                had.value("config_file", std::string("?")) +
                "); only `problems`, `seeds`, `only` and methods the folder does not hold may "
                "change on --resume. Use another --out");
}

// Refuses (without allow_version_change) to add episodes of this build and these models to
// episodes of others.
void check_provenance(const EvalOptions& o, const std::vector<std::string>& differences) {
  if (differences.empty() || o.allow_version_change) return;
  std::string list;
  for (const std::string& d : differences) list += "\n  - " + d;
  throw Error(
      (fs::path(o.out_dir) / "eval.json").string() +
      ": the recorded episodes were made by another build or with other model files:" + list +
      "\nResuming would mix them in one table. Use another --out for a fresh evaluation, "
      "or pass --allow-version-change to continue deliberately (the change is recorded "
      "in eval.json, and every episode keeps its own nerp_version and model_hash).");
}

// RUN/eval.json: written once the inputs are known to be good; on resume the provenance gains
// the methods new to the folder, and an allowed change is appended to "changes".
void claim_folder(const EvalConfig& c, const EvalOptions& o, const Provenance& now,
                  const std::vector<std::string>& differences, std::size_t recorded) {
  const fs::path meta = fs::path(o.out_dir) / "eval.json";
  json j;
  if (fs::exists(meta)) {
    j = json::parse(read_file(meta.string()));
    // check_folder() found it the same evaluation; methods new to the folder are fixed now.
    j["fingerprint"] = union_fingerprint(j["fingerprint"].get<std::string>(), c.fingerprint);
  } else {
    j["nerp_version"] = version_string();
    j["config_file"] = c.file;
    j["fingerprint"] = c.fingerprint;
  }
  const json before = j;
  json prov = j.value("provenance", json::object());
  // A folder from before provenance: what it knew is the creating build.
  if (!prov.contains("nerp_version"))
    prov["nerp_version"] = j.value("nerp_version", std::string("unrecorded"));
  if (!differences.empty()) {
    j["changes"].push_back({{"allowed_by", "--allow-version-change"},
                            {"episodes_recorded_before", recorded},
                            {"from", prov},
                            {"differences", differences}});
  }
  prov["nerp_version"] = now.nerp_version;
  for (const auto& [method, hash] : now.model_hashes) prov["models"][method] = hash;
  j["provenance"] = prov;
  if (j != before || !fs::exists(meta)) atomic_write(meta.string(), j.dump(2) + "\n");
}

EpisodeRecord make_record(const ProblemSetSpec& set, const MethodSpec& m, std::uint64_t seed,
                          const EvalProblem& p, const std::vector<double>& thresholds,
                          const Provenance& prov) {
  EpisodeRecord r;
  r.nerp_version = prov.nerp_version;
  r.model_hash = prov.model_hashes.at(m.name);
  r.min_moves = p.min_moves;
  r.problem_set = set.name;
  r.method = m.name;
  r.seed = seed;
  r.problem = p.index;
  r.objects = p.scene.size();
  r.thresholds = thresholds;
  r.success.assign(thresholds.size(), 0);
  return r;
}

void fill_record(const EpisodeResult& e, EpisodeRecord& r) {
  r.success = e.success;
  r.actions = e.actions;
  r.failed_executions = e.failed_executions;
  r.failure_modes = failure_mode_names(e.failure_modes);
  r.horizon = e.horizon;
  r.out_of_budget = e.out_of_budget;
  r.stopped = e.stopped_by_policy;
  r.end_reason = to_string(e.end_reason);
  r.final_error = e.final_error;
  r.max_error = e.max_error;
  r.decision_seconds = e.decision_seconds;
  r.table_error = e.table_extent_error;
}

// The problem sets of c with their manifests; warns when a set was rendered at another
// camera than the evaluation renders.
void load_sets(const EvalConfig& c, std::vector<std::vector<EvalProblem>>& problems,
               std::vector<sim::DatasetManifest>& manifests) {
  for (const ProblemSetSpec& s : c.problem_sets) {
    problems.push_back(load_problem_set(s, c.problems));
    manifests.push_back(sim::DatasetReader(s.data).manifest());
    const sim::CameraIntrinsics want = c.episode.view.camera.scaled(c.episode.view.render_scale);
    const sim::CameraIntrinsics& had = manifests.back().camera;
    if (had.width != want.width || had.height != want.height || had.fx != want.fx)
      logging::warn(s.data, ": rendered at ", had.width, "x", had.height, " fx ", had.fx,
                    ", the evaluation renders ", want.width, "x", want.height, " fx ", want.fx);
  }
}

// Every (set, seed, problem, method) episode in that order; the ones `done` holds are counted
// as reused, the others returned to run.
std::vector<WorkItem> work_list(const EvalConfig& c,
                                const std::vector<std::vector<EvalProblem>>& problems,
                                const std::set<EpisodeRecord::Key>& done, EvalReport& rep) {
  std::vector<WorkItem> todo;
  for (std::size_t s = 0; s < c.problem_sets.size(); ++s)
    for (const std::uint64_t seed : c.seeds)
      for (std::size_t p = 0; p < problems[s].size(); ++p)
        for (std::size_t m = 0; m < c.methods.size(); ++m) {
          ++rep.episodes_total;
          const EpisodeRecord::Key key{c.problem_sets[s].name, c.methods[m].name, seed,
                                       problems[s][p].index};
          if (done.count(key))
            ++rep.episodes_reused;
          else
            todo.push_back({s, m, p, seed});
        }
  return todo;
}

// The work list on worker threads, each with its own policies and networks, on every rank of
// the job (core/work_queue.h deals the episodes one at a time, so ranks and threads that finish
// early take the next one); every finished episode reaches rank 0's log at once. Stops early on
// Ctrl-C; rethrows the first error that is not an episode's own (an episode that throws is
// recorded as a failure).
class EvalWorkers {
 public:
  // log: rank 0's episode log (null on the other ranks).
  EvalWorkers(const EvalConfig& c, const std::vector<std::vector<EvalProblem>>& problems,
              const std::vector<WorkItem>& todo, const Provenance& now, EpisodeLog* log,
              EvalReport& rep, int jobs)
      : c_(c),
        problems_(problems),
        todo_(todo),
        now_(now),
        log_(log),
        rep_(rep),
        jobs_(jobs),
        queue_(todo.size()) {}

  // workers: one list of method instances per thread (c.methods order).
  void run(std::vector<std::vector<std::unique_ptr<MethodInstance>>>& workers, bool progress) {
    const bool quiet = !progress || !dist::is_root();
    if (quiet) ProgressBar::set_quiet(true);
    ProgressBar bar("eval", static_cast<std::int64_t>(todo_.size()));
    const std::size_t n_threads =
        std::min<std::size_t>(workers.size(), std::max<std::size_t>(todo_.size(), 1));
    std::atomic<std::size_t> returned{0};
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < n_threads; ++k)
      threads.emplace_back([this, &workers, &returned, k] {
        work(workers[k]);
        ++returned;
      });
    try {
      queue_.serve([&] { return returned == n_threads; },
                   [&](const std::string& line) { record(line, bar); });
    } catch (...) {
      // The log could not take a record (a full disk): no new episodes; the ones in flight end.
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (!first_error_) first_error_ = std::current_exception();
      }
      queue_.stop();
    }
    for (auto& t : threads) t.join();
    bar.finish();
    if (quiet) ProgressBar::set_quiet(false);
    if (first_error_) std::rethrow_exception(first_error_);
  }

 private:
  void work(std::vector<std::unique_ptr<MethodInstance>>& policies) {
#ifdef _OPENMP
    // A new std::thread starts from OpenMP's default ICVs (all cores), not from the count that
    // configure_runtime set in the main thread: this thread's OpenMP regions (autograd's segment
    // max, PCL) take the GEMMs' count. With one worker they had run on all cores, and beside a
    // busy core spun in barriers for most of the episode.
    omp_set_num_threads(jobs_ > 1 || dist::size() > 1 ? 1 : runtime_threads());
#endif
    try {
      while (const std::optional<std::size_t> t = queue_.next()) {
        if (interrupted()) {
          queue_.stop();
          break;
        }
        queue_.finish(episode(todo_[*t], policies).to_json_line());
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!first_error_) first_error_ = std::current_exception();
      queue_.stop();
    }
  }

  // Rank 0's main thread: a finished episode (from any rank) into the log and the counters.
  void record(const std::string& line, ProgressBar& bar) {
    const EpisodeRecord r = EpisodeRecord::from_json_line(line, "an episode from a worker");
    log_->append(r);
    ++rep_.episodes_run;
    solved_ += r.success[static_cast<std::size_t>(c_.primary_threshold)] ? 1 : 0;
    rep_.episode_errors += r.error.empty() ? 0 : 1;
    bar.set_postfix("solved " + std::to_string(solved_) + "/" + std::to_string(rep_.episodes_run));
    bar.tick();
  }

  // One episode as its record; an nerp::Error inside it is the record's error.
  EpisodeRecord episode(const WorkItem& w, std::vector<std::unique_ptr<MethodInstance>>& policies) {
    const ProblemSetSpec& set = c_.problem_sets[w.set];
    const MethodSpec& m = c_.methods[w.method];
    const EvalProblem& p = problems_[w.set][w.problem];
    EpisodeRecord r = make_record(set, m, w.seed, p, c_.episode.thresholds, now_);
    const auto e0 = std::chrono::steady_clock::now();
    try {
      Rng rng = Rng(w.seed).split(static_cast<std::uint64_t>(p.index));
      // A new executor per episode: the Panda keeps its arm where the last move left it, which
      // must not carry over from whatever episode this worker ran before.
      const std::unique_ptr<Executor> executor = make_executor(c_, m, *policies[w.method]);
      fill_record(run_episode(p.scene, p.camera_pose, policies[w.method]->policy(), *executor,
                              m.episode, rng),
                  r);
    } catch (const Error& e) {
      r.error = e.what();
      r.end_reason = to_string(EndReason::kError);
      logging::warn(set.name, " ", m.name, " seed ", w.seed, " problem ", p.index, ": ", e.what());
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
    return r;
  }

  const EvalConfig& c_;
  const std::vector<std::vector<EvalProblem>>& problems_;
  const std::vector<WorkItem>& todo_;
  const Provenance& now_;
  EpisodeLog* log_;
  EvalReport& rep_;
  int jobs_;
  dist::WorkQueue queue_;
  std::mutex mu_;  // guards first_error_
  std::exception_ptr first_error_;
  std::int64_t solved_ = 0;
};

// The work list as text (rank 0 tells the other ranks what is left to run), and back.
std::string work_list_text(const std::vector<WorkItem>& todo) {
  std::string out;
  for (const WorkItem& w : todo)
    out += std::to_string(w.set) + " " + std::to_string(w.method) + " " +
           std::to_string(w.problem) + " " + std::to_string(w.seed) + "\n";
  return out;
}
std::vector<WorkItem> parse_work_list(const std::string& text) {
  std::vector<WorkItem> todo;
  std::istringstream in(text);
  for (WorkItem w; in >> w.set >> w.method >> w.problem >> w.seed;) todo.push_back(w);
  return todo;
}

// The records of the log that this configuration asks for (a log may hold more problems).
std::vector<EpisodeRecord> wanted_records(const EvalConfig& c,
                                          const std::vector<std::vector<EvalProblem>>& problems,
                                          const std::vector<EpisodeRecord>& logged) {
  std::set<EpisodeRecord::Key> wanted;
  for (std::size_t s = 0; s < c.problem_sets.size(); ++s)
    for (const std::uint64_t seed : c.seeds)
      for (const EvalProblem& p : problems[s])
        for (const MethodSpec& m : c.methods)
          wanted.insert({c.problem_sets[s].name, m.name, seed, p.index});
  std::vector<EpisodeRecord> records;
  for (const EpisodeRecord& r : logged)
    if (wanted.count(r.key())) records.push_back(r);
  return records;
}

}  // namespace

EvalReport run_evaluation(const EvalConfig& c, const EvalOptions& o) {
  NERP_CHECK(o.jobs >= 1, "--jobs: expected >= 1, got " + std::to_string(o.jobs));
  NERP_CHECK(!o.out_dir.empty(), "run_evaluation: no output folder");
  const auto t0 = std::chrono::steady_clock::now();
  // An MPI job (docs/design.md §16): every rank loads the problems and its own networks; rank 0
  // alone holds the folder (checks, lock, log, outputs) and tells the others what is left to
  // run; the episodes are dealt one at a time (core/work_queue.h) and recorded by rank 0.
  dist::check_same("the evaluation configuration and --out, --resume, --allow-version-change",
                   c.resolved + "\n" + fs::absolute(o.out_dir).string() + "\n" +
                       std::to_string(o.resume) + std::to_string(o.allow_version_change));
  const std::string log_path = (fs::path(o.out_dir) / "episodes.jsonl").string();
  const int jobs = o.jobs;
  std::vector<std::vector<EvalProblem>> problems;
  std::vector<sim::DatasetManifest> manifests;
  std::vector<std::vector<std::unique_ptr<MethodInstance>>> workers(static_cast<std::size_t>(jobs));
  Provenance now;
  std::optional<FolderLock> lock;
  std::optional<EpisodeLog> log;
  EvalReport rep;
  rep.ranks = dist::size();
  std::vector<WorkItem> todo;
  std::string error;  // this rank's setup error; every rank stops on any rank's
  try {
    std::vector<EpisodeRecord> recorded;
    if (dist::is_root()) {
      if (fs::exists(log_path)) recorded = EpisodeLog::read(log_path);
      check_folder(c, o, recorded.size());
    }
    // Everything that can fail on bad input, before any work: datasets, then networks.
    load_sets(c, problems, manifests);
    check_splits(c, manifests);
    check_model_folders(c);
    // One worker: the planner's own GEMM threads (planner.threads, 1 by default: its GEMMs have
    // tens of rows, and a two-thread GEMM beside a busy core waits in OpenMP barriers; it was
    // 0 = all cores here, README "Performance"). Several workers, or several MPI ranks (which
    // may share a node): one thread each. The thread count changes the last digits of a
    // record (OpenMP regions split their sums by thread), not its actions.
    // The most any NeRP method asks for; planner.threads = 0 (all cores) stays 0.
    int threads = 1;
    for (const MethodSpec& m : c.methods)
      if (m.kind == PolicyKind::kNerp && threads != 0)
        threads = m.planner.threads == 0 ? 0 : std::max(threads, m.planner.threads);
    configure_runtime(jobs > 1 || dist::size() > 1 ? 1 : threads);
    for (auto& w : workers)
      for (const MethodSpec& m : c.methods) w.push_back(instantiate(m));
    now.nerp_version = version_string();
    for (const MethodSpec& m : c.methods) now.model_hashes[m.name] = method_model_hash(m);
    if (dist::is_root()) {
      const fs::path meta_path = fs::path(o.out_dir) / "eval.json";
      const std::vector<std::string> differences = provenance_differences(
          fs::exists(meta_path) ? read_file(meta_path.string()) : "", recorded, now);
      check_provenance(o, differences);
      if (!differences.empty())
        logging::warn(o.out_dir,
                      ": resuming across a version or model change (--allow-version-change)");
      fs::create_directories(o.out_dir);
      lock.emplace(o.out_dir, "nerp eval");
      claim_folder(c, o, now, differences, recorded.size());
      log.emplace(log_path);
      rep.torn_lines = log->torn_lines();
      if (rep.torn_lines)
        logging::warn(log_path, ": dropped a torn last line (an episode interrupted mid-write)");
      std::set<EpisodeRecord::Key> done;
      for (const EpisodeRecord& r : log->records()) done.insert(r.key());
      todo = work_list(c, problems, done, rep);
      atomic_write((fs::path(o.out_dir) / "config.yaml").string(), c.resolved);
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  dist::check_all(error);
  if (dist::size() > 1) todo = parse_work_list(dist::broadcast(work_list_text(todo)));
  logging::info(version_string(), ": eval ", c.methods.size(), " methods x ", c.problem_sets.size(),
                " sets x ", c.problems, " problems x ", c.seeds.size(),
                " seeds = ", rep.episodes_total, " episodes (", rep.episodes_reused, " recorded, ",
                todo.size(), " to run) on ", jobs, " workers",
                dist::size() > 1 ? " on each of " + std::to_string(dist::size()) + " MPI ranks"
                                 : std::string(),
                " -> ", o.out_dir);

  // An error here is this rank's alone: the CLI ends the whole job on it (dist::abort), with
  // every episode finished so far in rank 0's log.
  EvalWorkers(c, problems, todo, now, log ? &*log : nullptr, rep, jobs)
      .run(workers, o.progress_bar);
  if (dist::is_root()) {
    try {
      rep.interrupted = rep.episodes_reused + rep.episodes_run < rep.episodes_total;
      const std::vector<EpisodeRecord> records = wanted_records(c, problems, log->records());
      rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rep.summary = summarize(records, row_specs(c), c.episode.thresholds, c.primary_threshold,
                              c.table, c.title);
      detail::write_eval_outputs(c, rep, manifests, problems, records, jobs, o.out_dir);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  dist::check_all(error);
  rep.interrupted = dist::broadcast(rep.interrupted ? "1" : "0") == "1";
  return rep;
}

}  // namespace nerp::plan
