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
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plan/collision_checker.h"
#include "plan/eval_config.h"
#include "plan/eval_record.h"
#include "plan/eval_tables.h"
#include "plan/policy.h"
#include "sim/dataset_manifest.h"
#include "sim/scene.h"

namespace nerp::plan {

struct EvalProblem {
  std::int64_t index = 0;  // generator index in the dataset
  sim::SceneSpec scene;
  int min_moves = 0;  // sim::min_moves_lower_bound of the scene's spot permutation
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();  // of its initial view
};

// The first `count` problems of a problem set's dataset.
//   throws: nerp::Error naming the folder and the `nerp datagen` command that makes it when the
//           folder is missing, or the count it holds when it has fewer problems.
std::vector<EvalProblem> load_problem_set(const ProblemSetSpec& set, std::int64_t count);

// A dataset's split as its datagen config recorded it ("train", "validation", "test"), "" when
// the config did not say.
std::string manifest_split(const sim::DatasetManifest& manifest);

// The validation/test separation of issue 15: every set's split is its spec's `split`, else
// its manifest's, else "test".
//   requires: manifests[k] is the manifest of config.problem_sets[k].
//   throws: nerp::Error "<config file>: problem_sets.<name>.split: ..." when a spec's split
//           contradicts its manifest's, and "<config file>: problem_sets.<a>.data and
//           problem_sets.<b>.data: ..." when a validation set and a test set were drawn with
//           the same datagen seed (the test problems would be tuned on).
void check_splits(const EvalConfig& config, const std::vector<sim::DatasetManifest>& manifests);

// Every model folder the methods name exists, before any network is loaded.
//   throws: nerp::Error "<config file>: methods.<name>.model: <folder>: no such model folder"
//           (with the method's `train` command when it has one), the same for `collision`.
void check_model_folders(const EvalConfig& config);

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

// What the episodes of a method were made with: SHA-256 over the lines "core <hash>" and
// "collision <hash>" (model_folder_hash of each folder the method loads; "geometric <gap>" or
// "none" for what it does not load). The expert loads nothing and has a constant hash.
//   throws: nerp::Error naming a model folder that is missing or incomplete.
std::string method_model_hash(const MethodSpec& method);

// The build and the models of an evaluation (RUN/eval.json "provenance"); every episode record
// carries the same two fields.
struct Provenance {
  std::string nerp_version;                         // version_string()
  std::map<std::string, std::string> model_hashes;  // method name -> method_model_hash
};

// How the recorded episodes and RUN/eval.json (parsed; may be empty for a fresh folder) differ
// from `now`: one line per difference ("nerp version: ...", "models of method nerp: ..."), empty
// when nothing does. Only methods of `now` are compared; records without provenance (older
// logs) are judged by eval.json's.
std::vector<std::string> provenance_differences(const std::string& eval_json,
                                                const std::vector<EpisodeRecord>& records,
                                                const Provenance& now);

struct EvalOptions {
  std::string out_dir;
  int jobs = 1;         // worker threads
  bool resume = false;  // continue the evaluation recorded in out_dir
  // Resume although the recorded episodes were made by another build or with other model files
  // (provenance_differences); without it such a resume is refused. The change is recorded in
  // eval.json ("changes"), and every episode keeps its own version and model hash.
  bool allow_version_change = false;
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
  int ranks = 1;  // MPI ranks of the job, each with `jobs` workers
  // Over every recorded episode of this config (also when interrupted); empty on ranks > 0.
  EvalSummary summary;
};

// Under mpirun every rank calls it with the same config and options (checked): the episodes
// are shared among the ranks' workers, rank 0 writes the folder, and the report's counts and
// summary are rank 0's (`interrupted` is every rank's).
// requires: opts.jobs >= 1. Writes only into opts.out_dir (created).
//   throws: nerp::Error when out_dir holds an evaluation and !opts.resume, when it holds one of
//           another configuration, when a problem set or run folder is missing or bad.
EvalReport run_evaluation(const EvalConfig& config, const EvalOptions& opts);

// Rows (sets x methods, in config order) with their labels and paper keys.
std::vector<RowSpec> row_specs(const EvalConfig& config);

}  // namespace nerp::plan
