// The evaluation harness end to end on a tiny dataset (2 problems of 2 objects): every episode
// once, results independent of --jobs, resume skipping recorded episodes and redoing a torn
// one, and the errors a user can run into.
#include <unistd.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "plan/eval_harness.h"
#include "plan/model_bundle.h"
#include "sim/datagen_run.h"

namespace nerp::plan {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("nerp-eval-test-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string str() const { return path.string(); }
};

// Two 2-object problems, rendered at 160x120 (made once for the whole suite).
const std::string& tiny_dataset() {
  static TempDir dir("data");
  static const bool made = [] {
    Config cfg = Config::parse(
        "seed: 1000\nproblems: 2\nscene: {num_objects: 2}\n"
        "datagen: {problems_per_shard: 2, points_per_object: 32, render_scale: 0.25}\n",
        "tiny.yaml");
    const sim::DatagenParams p = sim::DatagenParams::from_config(cfg);
    sim::DatagenRunOptions o;
    o.out_dir = dir.str();
    o.progress_bar = false;
    sim::run_datagen(p, o);
    return true;
  }();
  (void)made;
  return dir.path.native();
}

// The same with objects at half size (the Panda's gripper opens 8 cm) rendered at 320x240, so
// that grasps from the observed clouds can succeed.
const std::string& small_objects_dataset() {
  static TempDir dir("small");
  static const bool made = [] {
    Config cfg = Config::parse(
        "seed: 1001\nproblems: 2\nscene: {num_objects: 2}\nobjects: {scale: 0.5}\n"
        "datagen: {problems_per_shard: 2, points_per_object: 32, render_scale: 0.5}\n",
        "small.yaml");
    sim::DatagenRunOptions o;
    o.out_dir = dir.str();
    o.progress_bar = false;
    sim::run_datagen(sim::DatagenParams::from_config(cfg), o);
    return true;
  }();
  (void)made;
  return dir.path.native();
}

EvalConfig tiny_config(const TempDir& where, const std::vector<std::string>& overrides = {}) {
  const std::string yaml =
      "table: table1\nproblems: 2\nseeds: [1]\n"
      "problem_sets:\n  tiny:\n    data: \"" +
      tiny_dataset() +
      "\"\n"
      "    datagen: \"nerp datagen --out somewhere\"\n"
      "methods:\n"
      "  expert: {policy: expert, paper: expert}\n"
      "  heuristic: {policy: heuristic, collision: geometric, paper: heuristic}\n"
      "episode:\n  render_scale: 0.25\n"
      "  perception: {segmentation: {method: oracle}, alignment: oracle}\n"
      "teleport: {drop_height: 0.002}\n";
  fs::create_directories(where.path);
  const std::string file = (where.path / "eval.yaml").string();
  atomic_write(file, yaml);
  return EvalConfig::load(file, overrides);
}

EvalReport run(const EvalConfig& c, const std::string& out, int jobs, bool resume = false,
               bool allow_version_change = false) {
  EvalOptions o;
  o.out_dir = out;
  o.jobs = jobs;
  o.resume = resume;
  o.allow_version_change = allow_version_change;
  o.progress_bar = false;
  return run_evaluation(c, o);
}

std::vector<EpisodeRecord> log_of(const std::string& out) {
  return EpisodeLog::read((fs::path(out) / "episodes.jsonl").string());
}

void expect_same_outcomes(std::vector<EpisodeRecord> a, std::vector<EpisodeRecord> b) {
  auto by_key = [](const EpisodeRecord& x, const EpisodeRecord& y) { return x.key() < y.key(); };
  std::sort(a.begin(), a.end(), by_key);
  std::sort(b.begin(), b.end(), by_key);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].key(), b[k].key());
    EXPECT_EQ(a[k].success, b[k].success);
    EXPECT_EQ(a[k].actions, b[k].actions);
    EXPECT_DOUBLE_EQ(a[k].final_error, b[k].final_error);
  }
}

TEST(EvalHarness, RunsEveryEpisodeOnceAndWritesTheResults) {
  TempDir dir("run");
  const EvalConfig c = tiny_config(dir);
  const std::string out = (dir.path / "out").string();
  const EvalReport r = run(c, out, 2);
  EXPECT_EQ(r.episodes_total, 4);  // 2 problems x 2 methods x 1 seed
  EXPECT_EQ(r.episodes_run, 4);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(log_of(out).size(), 4u);
  for (const char* f :
       {"results.json", "results.csv", "results.md", "results.png", "config.yaml", "eval.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  ASSERT_EQ(r.summary.rows.size(), 2u);
  EXPECT_EQ(r.summary.rows[0].episodes, 2);
  EXPECT_EQ(r.summary.rows[0].errors, 0);
  // The model-based expert solves these small swaps.
  EXPECT_DOUBLE_EQ(r.summary.rows[0].success_rate[0].mean, 1.0);
  const std::string md = read_file((fs::path(out) / "results.md").string());
  EXPECT_NE(md.find("90.67 ± 0.60"), std::string::npos) << md;
  const std::string js = read_file((fs::path(out) / "results.json").string());
  EXPECT_NE(js.find("\"datagen_seed\": 1000"), std::string::npos);
  EXPECT_NE(js.find("\"nerp_version\""), std::string::npos);

  // Without --resume the folder is not reused.
  EXPECT_THROW(run(c, out, 1), Error);
  // With it, nothing is left to do and the numbers are the same.
  const EvalReport again = run(c, out, 1, true);
  EXPECT_EQ(again.episodes_run, 0);
  EXPECT_EQ(again.episodes_reused, 4);
  EXPECT_DOUBLE_EQ(again.summary.rows[1].success_rate[1].mean,
                   r.summary.rows[1].success_rate[1].mean);

  // The same episodes on one worker give the same outcomes.
  const std::string out1 = (dir.path / "out1").string();
  run(c, out1, 1);
  expect_same_outcomes(log_of(out), log_of(out1));
}

TEST(EvalHarness, ResumeRedoesATornLastLineOnly) {
  TempDir dir("torn");
  const EvalConfig c = tiny_config(dir, {"only=[expert]"});
  const std::string out = (dir.path / "out").string();
  run(c, out, 1);
  const std::vector<EpisodeRecord> before = log_of(out);
  ASSERT_EQ(before.size(), 2u);
  // Tear the last line, as a kill during the append would.
  const std::string path = (fs::path(out) / "episodes.jsonl").string();
  const std::string text = read_file(path);
  const std::size_t last = text.rfind('\n', text.size() - 2);
  atomic_write(path, text.substr(0, last + 1 + 25));
  const EvalReport r = run(c, out, 1, true);
  EXPECT_EQ(r.torn_lines, 1);
  EXPECT_EQ(r.episodes_reused, 1);
  EXPECT_EQ(r.episodes_run, 1);
  expect_same_outcomes(before, log_of(out));
}

TEST(EvalHarness, ResumeMayChangeProblemsAndMethodsButNotTheRest) {
  TempDir dir("fingerprint");
  const std::string out = (dir.path / "out").string();
  run(tiny_config(dir, {"only=[expert]", "problems=1"}), out, 1);
  EXPECT_EQ(log_of(out).size(), 1u);
  // More problems and another method: only the missing episodes run.
  const EvalReport more = run(tiny_config(dir), out, 1, true);
  EXPECT_EQ(more.episodes_reused, 1);
  EXPECT_EQ(more.episodes_run, 3);
  // The method new to the folder is fixed from now on: another definition of it is refused.
  EXPECT_THROW(run(tiny_config(dir, {"methods.heuristic.geometric_gap=0.01"}), out, 1, true),
               Error);
  // Fewer problems: the results cover only the problems asked for.
  const EvalReport fewer = run(tiny_config(dir, {"problems=1"}), out, 1, true);
  EXPECT_EQ(fewer.episodes_run, 0);
  EXPECT_EQ(fewer.summary.rows[0].episodes, 1);
  // Another seed: only its episodes run, and the results cover only it.
  const EvalReport other_seed = run(tiny_config(dir, {"seeds=[2]", "problems=1"}), out, 1, true);
  EXPECT_EQ(other_seed.episodes_reused, 0);
  EXPECT_EQ(other_seed.episodes_run, 2);
  EXPECT_EQ(other_seed.summary.rows[0].episodes, 1);
  // A folder written when the fingerprint still held the seeds resumes too.
  const fs::path meta = fs::path(out) / "eval.json";
  nlohmann::json j = nlohmann::json::parse(read_file(meta.string()));
  j["fingerprint"] = "seeds: [1]\n" + j["fingerprint"].get<std::string>();
  atomic_write(meta.string(), j.dump());
  EXPECT_EQ(run(tiny_config(dir, {"problems=1"}), out, 1, true).episodes_run, 0);
  // Anything else is another evaluation.
  EXPECT_THROW(run(tiny_config(dir, {"episode.max_failed_executions=2"}), out, 1, true), Error);
}

TEST(EvalHarness, EpisodesCarryProvenanceAndResumeRefusesToMixBuildsOrModels) {
  TempDir dir("provenance");
  const std::string out = (dir.path / "out").string();
  run(tiny_config(dir, {"problems=1"}), out, 1);
  const std::vector<EpisodeRecord> recs = log_of(out);
  ASSERT_EQ(recs.size(), 2u);
  for (const EpisodeRecord& r : recs) {
    EXPECT_EQ(r.nerp_version, version_string());
    EXPECT_EQ(r.model_hash.size(), 64u);
    // The tiny set's problems are 2-object swaps: 2 moves + 1 storage move.
    EXPECT_EQ(r.min_moves, 3);
  }
  // The geometric collision test and the expert differ, so do their hashes.
  EXPECT_NE(recs[0].model_hash, recs[1].model_hash);
  const fs::path meta = fs::path(out) / "eval.json";
  nlohmann::json j = nlohmann::json::parse(read_file(meta.string()));
  EXPECT_EQ(j["provenance"]["nerp_version"], version_string());
  EXPECT_EQ(j["provenance"]["models"]["heuristic"].get<std::string>().size(), 64u);

  // Another build recorded the folder: refused, saying what differs and how to go on.
  j["provenance"]["nerp_version"] = "nerp 0.0.1 (0ld0ld0)";
  atomic_write(meta.string(), j.dump());
  try {
    run(tiny_config(dir), out, 1, true);
    ADD_FAILURE() << "resume across builds accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("nerp version: recorded 'nerp 0.0.1 (0ld0ld0)', this build '" +
                       version_string() + "'"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("--allow-version-change"), std::string::npos) << msg;
  }
  EXPECT_EQ(log_of(out).size(), 2u);  // nothing ran
  // Deliberately: runs, and eval.json records the change.
  const EvalReport r = run(tiny_config(dir), out, 1, true, true);
  EXPECT_EQ(r.episodes_run, 2);
  j = nlohmann::json::parse(read_file(meta.string()));
  ASSERT_EQ(j["changes"].size(), 1u);
  EXPECT_EQ(j["changes"][0]["from"]["nerp_version"], "nerp 0.0.1 (0ld0ld0)");
  EXPECT_EQ(j["changes"][0]["episodes_recorded_before"], 2);
  EXPECT_EQ(j["provenance"]["nerp_version"], version_string());
  // Now consistent again: a plain resume works.
  EXPECT_EQ(run(tiny_config(dir), out, 1, true).episodes_run, 0);

  // An episode copied in from a folder of other models is caught by its own hash.
  const std::string log = (fs::path(out) / "episodes.jsonl").string();
  EpisodeRecord copied = log_of(out).front();
  copied.problem = 99;
  copied.model_hash = std::string(64, '0');
  {
    std::ofstream f(log, std::ios::app);
    f << copied.to_json_line() << "\n";
  }
  try {
    run(tiny_config(dir), out, 1, true);
    ADD_FAILURE() << "an episode of other models accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 recorded episodes of method " + copied.method +
                                         " made with other model files"),
              std::string::npos)
        << e.what();
  }
}

TEST(EvalHarness, ModelHashesCoverTheFilesTheLoadersRead) {
  TempDir dir("hash");
  fs::create_directories(dir.path / "m");
  atomic_write((dir.path / "m" / "config.yaml").string(), "model: {}\n");
  atomic_write((dir.path / "m" / "model.safetensors").string(), "weights");
  const std::string h = model_folder_hash((dir.path / "m").string());
  EXPECT_EQ(h.size(), 64u);
  // Other files of a run folder (checkpoints, metrics) do not change it; the weights do.
  atomic_write((dir.path / "m" / "metrics.csv").string(), "step,loss\n");
  EXPECT_EQ(model_folder_hash((dir.path / "m").string()), h);
  atomic_write((dir.path / "m" / "model.safetensors").string(), "weightz");
  EXPECT_NE(model_folder_hash((dir.path / "m").string()), h);
  EXPECT_THROW(model_folder_hash((dir.path / "none").string()), Error);
  // A method's hash names the collision model it loads.
  MethodSpec geo;
  geo.kind = PolicyKind::kHeuristic;
  geo.collision = "geometric";
  MethodSpec none = geo;
  none.collision = "none";
  EXPECT_NE(method_model_hash(geo), method_model_hash(none));
  MethodSpec net = geo;
  net.collision = (dir.path / "m").string();
  EXPECT_NE(method_model_hash(net), method_model_hash(geo));
}

TEST(EvalHarness, AnInterruptStopsCleanlyAndResumeFinishes) {
  TempDir dir("interrupt");
  const EvalConfig c = tiny_config(dir, {"only=[expert]"});
  const std::string out = (dir.path / "out").string();
  set_interrupted(true);
  const EvalReport stopped = run(c, out, 2);
  set_interrupted(false);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.episodes_run, 0);
  const std::string md = read_file((fs::path(out) / "results.md").string());
  EXPECT_NE(md.find("Incomplete"), std::string::npos) << md;
  const EvalReport done = run(c, out, 2, true);
  EXPECT_FALSE(done.interrupted);
  EXPECT_EQ(done.episodes_run, 2);
  EXPECT_EQ(read_file((fs::path(out) / "results.md").string()).find("Incomplete"),
            std::string::npos);
}

TEST(EvalHarness, PandaMethodsGetThePandaExecutorAndItsFailuresAreCounted) {
  TempDir dir("panda");
  // Short MPPI segments keep the test fast; failures (timeouts included) are what is checked.
  const EvalConfig c =
      tiny_config(dir, {"methods.heuristic.executor=panda", "panda.mppi.samples=16",
                        "panda.max_control_steps=60", "episode.render_scale=0.5",
                        "problem_sets.tiny.data=" + small_objects_dataset()});
  for (const MethodSpec& m : c.methods) {
    const auto inst = instantiate(m);
    EXPECT_EQ(make_executor(c, m, *inst)->name(), m.name == "heuristic" ? "panda" : "teleport");
  }
  const std::string out = (dir.path / "out").string();
  const EvalReport r = run(c, out, 1);
  EXPECT_EQ(r.episodes_run, 4);
  const std::set<std::string> panda_modes{"no grasp", "no ik", "collision", "timeout", "placement"};
  int failures = 0;
  for (const EpisodeRecord& e : log_of(out)) {
    EXPECT_TRUE(e.error.empty()) << e.error;
    int by_mode = 0;
    for (const auto& [mode, n] : e.failure_modes) {
      by_mode += n;
      if (e.method == "heuristic")
        EXPECT_TRUE(panda_modes.count(mode)) << mode;
      else
        EXPECT_EQ(mode, "placement");  // teleport's only mode
    }
    // Decisions without an action count as failed too, but have no executor mode.
    EXPECT_LE(by_mode, e.failed_executions) << e.method;
    if (e.method == "heuristic") failures += by_mode;
  }
  const std::string md = read_file((fs::path(out) / "results.md").string());
  EXPECT_NE(md.find("panda for heuristic"), std::string::npos) << md;
  EXPECT_EQ(md.find("Execution failures") != std::string::npos,
            r.summary.rows[0].failed_executions + r.summary.rows[1].failed_executions > 0)
      << md;
  std::printf("panda executions failed by mode: %d (in %d heuristic failed executions)\n", failures,
              r.summary.rows[1].failed_executions);
  // A fresh executor per episode: two workers give the same outcomes as one.
  const std::string out2 = (dir.path / "out2").string();
  run(c, out2, 2);
  expect_same_outcomes(log_of(out), log_of(out2));
}

TEST(EvalHarness, MissingDataNamesTheDatagenCommand) {
  TempDir dir("missing");
  const EvalConfig c = tiny_config(dir, {"problem_sets.tiny.data=/nonexistent/set"});
  try {
    run(c, (dir.path / "out").string(), 1);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nerp datagen --out somewhere"), std::string::npos)
        << e.what();
    // The set was pointed elsewhere: the advice makes that folder, not the config's.
    EXPECT_NE(std::string(e.what()).find("--out /nonexistent/set"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path / "out")) << "nothing is written on bad input";
  // More problems than the set holds.
  EXPECT_THROW(run(tiny_config(dir, {"problems=3"}), (dir.path / "out").string(), 1), Error);
  // A method whose model folder does not exist.
  EXPECT_THROW(run(tiny_config(dir, {"methods.heuristic.collision=/nonexistent/run"}),
                   (dir.path / "out").string(), 1),
               Error);
}

}  // namespace
}  // namespace nerp::plan
