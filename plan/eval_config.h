#pragma once
// An evaluation, as configs/eval/*.yaml describe it: which problem sets (dataset folders made
// by `nerp datagen` with seeds disjoint from training), which methods (policy kind, run
// folders, settings), how many problems, which evaluation seeds, and the episode around every
// decision (perception, camera, horizon, success radii, executor).
//
//   base: {file: ../plan/nerp.yaml, sections: [planner, episode, teleport]}  # core/config.h
//   runs: runs                      # substituted for "{runs}" in every path and command
//   problems: 500                   # the first N problems of every set
//   seeds: [1, 2, 3]
//   table: table1                   # the paper's table printed beside ours (or none)
//   only: []                        # method names to run (empty: all, in file order)
//   problem_sets:
//     objects-5: {data: "{runs}/eval/objects-5", datagen: "nerp datagen ... --out ...",
//                 split: validation}   # optional: else the dataset's manifest says (test)
//   methods:
//     expert: {label: Model-based expert, policy: expert, paper: expert}
//     nerp:   {policy: nerp, model: "{runs}/nerp-default", collision: "{runs}/collision-default",
//              planner_overrides: ["selector=random"]}
//     heuristic: {policy: heuristic, collision: geometric, settings: {...},
//                 episode_overrides: ["perception.segmentation.method=oracle"]}
//     nerp_panda: {policy: nerp, ..., executor: panda}   # teleport (default) | panda
//     no_dropout: {policy: nerp, model: "{runs}/nerp-no-dropout", train: "nerp train ..."}
//   planner: {...}                  # configs/plan/nerp.yaml's planner section (NeRP methods)
//   episode: {...}                  # plan/episode.h EpisodeParams
//   teleport: {...}                 # plan/teleport_executor.h TeleportParams
//   panda: {...}                    # plan/panda_executor.h PandaExecutorParams (panda methods)
//
// Sections are maps keyed by name (Config has no list indexing); their order in the file is
// the order of the rows.
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"
#include "plan/baseline_expert.h"
#include "plan/baseline_heuristic.h"
#include "plan/baseline_random.h"
#include "plan/episode.h"
#include "plan/panda_params.h"
#include "plan/planner_config.h"
#include "plan/teleport_executor.h"

namespace nerp::plan {

enum class PolicyKind { kExpert, kNerp, kHeuristic, kRandom };
std::string to_string(PolicyKind kind);

struct ProblemSetSpec {
  std::string name;     // key under problem_sets
  std::string label;    // row label when the sets are the rows (default: name)
  std::string data;     // dataset folder ({runs} substituted)
  std::string datagen;  // the command that makes it (for the error when it is missing)
  std::string paper;    // row key in the paper's table (Table II: the object count), or ""
  // "validation" or "test" when the config says (key `split`), else "": the dataset's
  // manifest says (`split` in configs/datagen-val.yaml), and a set that says nothing is a test
  // set. The harness refuses sets of different splits drawn with one datagen seed.
  std::string split;
};

struct MethodSpec {
  std::string name;   // key under methods
  std::string label;  // row label (default: name)
  PolicyKind kind = PolicyKind::kExpert;
  std::string paper;  // row key in the paper's table ("expert", "nerp", "no_dropout", ...)
  std::string model;  // nerp: the core-model run folder
  // nerp: the command that makes `model` when it does not exist yet (key `train`, e.g. the
  // no-dropout ablation's `nerp train --config configs/train/nerp-no-dropout.yaml ...`), shown
  // in the error; "" when not given.
  std::string train;
  // nerp, heuristic, random: a collision-net run folder, or "geometric" (CloudGapPairModel) or
  // "none" (no collision test). nerp with planner collision: none ignores it.
  std::string collision = "none";
  double geometric_gap = 0.005;  // collision: geometric
  // nerp, key `mode: paper` (default shipped): Algorithm 1 as the paper gives it, PaperMode's
  // overrides (plan/planner_config.h) applied before the method's own.
  bool paper_mode = false;
  PlannerConfig planner;  // nerp: planner with (paper mode's and) this method's planner_overrides
  std::vector<std::string> planner_overrides;
  // The shared episode section with this method's episode_overrides (e.g. perception with
  // oracle segmentation for one row); the success thresholds cannot differ between rows.
  EpisodeParams episode;
  std::vector<std::string> episode_overrides;
  ExpertPolicyParams expert;   // expert: section `settings`
  HeuristicParams heuristic;   // heuristic: section `settings`
  RandomRolloutParams random;  // random: section `settings`
  // Who carries the decisions out: "teleport" or "panda" (the Panda with grasps and MPPI; it
  // checks the held object with this method's collision model, `collision`).
  std::string executor = "teleport";
  // panda: the shared panda section with this method's panda_overrides (e.g.
  // ["physical_grasp=true"] for a row with the physical grasp), read only when given.
  PandaExecutorParams panda;
  std::vector<std::string> panda_overrides;
};

struct EvalConfig {
  std::string file;            // the YAML it came from
  std::string table = "none";  // table1 | table2 | table3 | unseen | none
  std::string title;           // heading of results.md
  std::string runs = "runs";
  std::int64_t problems = 500;
  std::vector<std::uint64_t> seeds{1, 2, 3};
  std::vector<ProblemSetSpec> problem_sets;
  std::vector<MethodSpec> methods;  // after `only`
  EpisodeParams episode;
  TeleportParams teleport;
  PandaExecutorParams panda;  // section `panda`, read when present or when a method uses it
  int primary_threshold = 0;  // index into episode.thresholds for steps and final error
  std::string resolved;       // Config::dump() of the whole file with overrides and defaults
  // eval_fingerprint(resolved): episodes recorded under one fingerprint stay valid when more
  // problems, seeds or other methods are asked for later (an episode is keyed by set, method,
  // seed and problem, and the tables cover only the ones asked for).
  std::string fingerprint;

  // Reads the file, applies "key.sub=value" overrides, validates every key (unknown keys are
  // errors naming the file and key). Does not touch the dataset or run folders.
  //   throws: nerp::Error "<file>: <key>: <problem>".
  static EvalConfig load(const std::string& path, const std::vector<std::string>& overrides);
};

// A resolved eval config (or an older fingerprint) without `problems`, `only` and `seeds`, the
// keys a resumed evaluation may change. Throws YAML errors on text that is not YAML.
// Map keys are sorted, so the order in which files (and `base:` chains) list keys does not matter.
std::string eval_fingerprint(const std::string& yaml);

// Whether episodes recorded under fingerprint `recorded` (a folder's eval.json, possibly of an
// older format) mean the same as under `fingerprint`: equal after eval_fingerprint(), except
// for methods that only one of them has (rows are keyed by method name, so a method added to a
// config later, e.g. nerp_paper, leaves the recorded episodes valid).
bool same_evaluation(const std::string& recorded, const std::string& fingerprint);

// What a folder records after a resume that same_evaluation() allowed: `fingerprint` with the
// methods only `recorded` has, so that a method's definition, once it has episodes, stays
// fixed even while a later config leaves it out.
std::string union_fingerprint(const std::string& recorded, const std::string& fingerprint);

}  // namespace nerp::plan
