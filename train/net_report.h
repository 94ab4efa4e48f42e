#pragma once
// How good each core net is at its own job, measured on the samples of a dataset (issue 15,
// section 2; `nerp eval-nets`). The joint validation loss of training says little about what
// the planner needs, so every figure here is one a planner step depends on:
//  - δ-proposal π_Ω on goal moves: the xy error of the dropout-off proposal, and of the best
//    of B dropout proposals (Algorithm 1 keeps the best rollout, so the best proposal is what
//    matters). xy only: the planner discards dz (objects rest on the table).
//  - π_Ω on storage moves: the fraction of dropout proposals that land on the table and clear
//    of the other objects' current and target spots (footprint circles), as observed and in
//    the world, beside what a uniform spot and the expert's own spot reach.
//  - goal net r_Ψ: ROC AUC of δ̄ (positive) against δ̄ + ε with hard_min <= |ε| <= hard_max
//    (the near misses it must tell apart when ranking proposals), and against storage moves.
//  - selector h_Φ: top-1 in the set of moves the expert could have made at that step (an object
//    not at its goal whose goal is free, or an object standing on another's goal), beside the
//    top-1 against the expert's own (random among those) pick.
#include <cstdint>
#include <string>
#include <vector>

#include "nn/nerp_model.h"
#include "train/dataset_samples.h"

namespace nerp::train {

struct NetReportOptions {
  int proposals = 16;         // B: dropout proposals per sample (the planner's num_proposals)
  double best_radius = 0.01;  // metres: "the best of B within this of δ̄"
  double hard_min = 0.005;    // metres: hard goal negatives' |ε| range
  double hard_max = 0.03;
  int hard_per_sample = 4;        // hard negatives per goal-move sample
  double at_goal = 0.001;         // metres: an object this close to its goal pose is at it
  std::uint64_t seed = 0;         // dropout masks and negatives: Rng(seed).split(problem index)
  std::int64_t max_problems = 0;  // 0 = every problem of the dataset

  void validate() const;  // throws nerp::Error naming the field
};

struct NetReport {
  std::int64_t problems = 0, samples = 0, goal_samples = 0, storage_samples = 0;
  SampleStats stats;
  // π_Ω, goal moves: per sample, xy metres.
  std::vector<double> goal_error;       // dropout off
  std::vector<double> goal_error_best;  // min over the B dropout proposals
  // What perception alone gives: ||(p_T - p_t)_i - δ̄|| of the moved node, xy. A net that
  // proposed exactly the observed offset would miss the expert's true move by this (the
  // partial views' lean), so it is the floor a goal proposal is measured against.
  std::vector<double> offset_error;
  std::vector<double> storage_error;  // storage moves, dropout off (storage spots are random)
  std::int64_t storage_proposals = 0, storage_valid = 0;  // B per storage sample
  // Per storage sample: the dropout-off proposal is valid; at least one of the B is (what the
  // planner's rollouts can pick from). Together with storage_valid they tell a wrong mean (the
  // net does not know where free space is) from a wide scatter (dropout throws it off).
  std::int64_t storage_det_valid = 0, storage_any_valid = 0;
  // References for those fractions: B spots drawn uniformly where the selected object's
  // footprint is on the table, per storage sample (what a proposal that knew nothing of the
  // scene would reach), and the expert's own label δ̄ from the observed p_t (per sample: the
  // partial views move the others' observed spots, so not every label is clear as seen).
  std::int64_t storage_uniform_valid = 0, storage_label_valid = 0;
  // The same judged in the world: the true move (the object's true spot + δ) against the other
  // objects' true current and target spots. The expert's labels are clear there by
  // construction, so this is the metric whose ceiling is 100%.
  std::int64_t storage_world_valid = 0, storage_world_label_valid = 0;
  // r_Ψ: sigmoid scores.
  std::vector<double> goal_scores;     // r_Ψ(z_i, δ̄) of goal moves
  std::vector<double> hard_scores;     // r_Ψ(z_i, δ̄ + ε)
  std::vector<double> storage_scores;  // r_Ψ(z_i, δ̄) of storage moves
  // The same goal and hard-negative rows scored by perception alone, -||δ - (p_T - p_t)_i||
  // (xy): what ranking by the observed offset reaches, the reference for auc_hard().
  std::vector<double> offset_goal_scores, offset_hard_scores;
  // h_Φ.
  std::int64_t top1_label = 0, top1_valid = 0, label_valid = 0;

  double auc_hard() const;
  double auc_hard_offset() const;  // of offset_goal_scores against offset_hard_scores
  double auc_storage() const;
  double best_within(double radius) const;    // fraction of goal samples
  double offset_within(double radius) const;  // of goal samples: offset_error <= radius
  double storage_valid_fraction() const;
  double storage_det_valid_fraction() const;          // of storage samples
  double storage_any_valid_fraction() const;          // of storage samples
  double storage_uniform_valid_fraction() const;      // of the uniform spots
  double storage_label_valid_fraction() const;        // of storage samples
  double storage_world_valid_fraction() const;        // of the proposals
  double storage_world_label_valid_fraction() const;  // of storage samples
};

// The moves the expert could make before expert step `step` of `problem`, per scene object:
// object o is valid when it is not within `at_goal` of its goal and its goal is free, or when
// its footprint stands on the goal of an object not at its goal (footprints: circles of the
// shapes' radii, as the scene sampler places them).
std::vector<bool> expert_valid_picks(const sim::Problem& problem, int step, double at_goal);

// Samples of every problem of the dataset in `dir` (problems the expert solved), made with
// `sample_options` (as training makes them), evaluated in eval mode; dropout only for the B
// proposals. The model's mode is restored. Shows a progress bar when `show_progress`.
//   throws: nerp::Error from the reader (naming the file), or when no sample can be made.
NetReport report_nets(nn::NerpModel<float>& model, const std::string& dir,
                      const SampleOptions& sample_options, const NetReportOptions& options,
                      bool show_progress = true);

// The report as text: one line per figure, each with its target from issue 15.
std::string format_report(const NetReport& r, const NetReportOptions& options);
// ... as JSON (figures and the options they were measured with).
std::string report_json(const NetReport& r, const NetReportOptions& options);
// Two panels: the goal-move δ error distributions (dropout off, best of B; log x) and r_Ψ's
// score distributions (goal moves, hard negatives, storage moves). Written atomically.
//   throws: nerp::Error naming the path when it cannot be written.
void plot_report(const NetReport& r, const NetReportOptions& options, const std::string& png);

}  // namespace nerp::train
