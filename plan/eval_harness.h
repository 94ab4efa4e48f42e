#pragma once
// The evaluation harness: every method of an EvalConfig on every problem of its problem sets,
// once per evaluation seed, in simulation (plan/episode.h with each method's executor), into a
// run folder:
//
//   RUN/eval.json        version, config file and fingerprint (checked on --resume)
//   RUN/config.yaml      the resolved configuration
//   RUN/episodes.jsonl   one line per finished episode (plan/eval_record.h), appended
//   RUN/results.json     metrics per row and seed, with the seeds, versions and config
//   RUN/results.csv      one line per row
//   RUN/results.md       the paper-shaped table, the paper's numbers beside ours
//   RUN/results.png      success at the primary radius per row, the paper's as diamonds
//
// Episode (set, method, seed, problem) runs with Rng(seed).split(problem's generator index)
// for the policy and the camera noise, so its result does not depend on --jobs, on the order
// of work or on the other methods. Each method's decisions are carried out by its executor
// (teleport, or the Panda with that method's collision model), made anew for every episode. Resume:
// recorded episodes are skipped (a torn last line is dropped); Ctrl-C stops after the episodes in
// flight, with every finished one recorded. Workers (--jobs) each own a World per episode, one
// policy per method and their networks; GEMMs then run on one thread each.
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plan/collision_checker.h"
#include "plan/eval_config.h"
#include "plan/eval_record.h"
#include "plan/eval_tables.h"
#include "plan/policy.h"
#include "sim/scene.h"

namespace nerp::plan {

struct EvalProblem {
  std::int64_t index = 0;  // generator index in the dataset
  sim::SceneSpec scene;
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // of its initial view
};

// The first `count` problems of a problem set's dataset.
//   throws: nerp::Error naming the folder and the `nerp datagen` command that makes it when the
//           folder is missing, or the count it holds when it has fewer problems.
std::vector<EvalProblem> load_problem_set(const ProblemSetSpec& set, std::int64_t count);

// A method's policy with the networks it owns (loaded from the run folders).
class MethodInstance {
 public:
  virtual ~MethodInstance() = default;
  virtual Policy& policy() = 0;
  // The pair collision model the policy uses (u_ξ or geometric), null for none; a Panda
  // executor of this method checks the held object with it.
  virtual const PairCollisionModel* collision() const { return nullptr; }
};
// The executor of `method` (config.teleport or config.panda), using `instance`'s collision model.
//   requires: instance outlives the executor.
std::unique_ptr<Executor> make_executor(const EvalConfig& config, const MethodSpec& method,
                                        const MethodInstance& instance);
//   throws: nerp::Error naming the run folder when a model cannot be loaded.
std::unique_ptr<MethodInstance> instantiate(const MethodSpec& method);

struct EvalOptions {
  std::string out_dir;
  int jobs = 1;         // worker threads
  bool resume = false;  // continue the evaluation recorded in out_dir
  bool progress_bar = true;
};

struct EvalReport {
  std::int64_t episodes_total = 0;   // sets x methods x seeds x problems
  std::int64_t episodes_reused = 0;  // already in episodes.jsonl
  std::int64_t episodes_run = 0;     // by this call
  std::int64_t episode_errors = 0;   // episodes of this call that threw (recorded as failures)
  int torn_lines = 0;                // dropped from episodes.jsonl
  bool interrupted = false;          // Ctrl-C / SIGTERM: rerun with resume to finish
  double seconds = 0;
  EvalSummary summary;  // over every recorded episode of this config (also when interrupted)
};

// requires: opts.jobs >= 1. Writes only into opts.out_dir (created).
//   throws: nerp::Error when out_dir holds an evaluation and !opts.resume, when it holds one of
//           another configuration, when a problem set or run folder is missing or bad.
EvalReport run_evaluation(const EvalConfig& config, const EvalOptions& opts);

// Rows (sets x methods, in config order) with their labels and paper keys.
std::vector<RowSpec> row_specs(const EvalConfig& config);

}  // namespace nerp::plan
