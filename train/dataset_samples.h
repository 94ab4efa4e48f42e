#pragma once
// Training samples from a nerp dataset (sim/dataset_reader.h): one CoreSample per expert step,
// built from the *observed* clouds (partial views, oracle segmentation), not from ground truth.
//
// For expert step k of a successful problem: the current view is the one before the step
// (the initial view for k = 0, else the view after step k - 1), the target view is the
// problem's target view. Nodes are the objects seen in both, in instance-id order; V_i is
// [centroid now, centroid in the target]. Labels: the moved object's node, the expert's
// translation δ̄, and y_r = 1 for a goal move, 0 for a storage move.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/dataset_problem.h"
#include "train/core_sample.h"

namespace nerp::train {

struct SampleStats {
  std::int64_t problems = 0;         // problems read
  std::int64_t failed_problems = 0;  // expert did not succeed: not used
  std::int64_t samples = 0;          // samples made
  std::int64_t unseen_moved = 0;     // steps skipped: the moved object not seen in both views
};

// Appends the samples of one problem to `out`.
void append_samples(const sim::Problem& problem, std::vector<CoreSample>& out, SampleStats& stats);

struct DatasetSplit {
  std::vector<CoreSample> train, val;
  SampleStats stats;
  std::vector<std::int64_t> val_problems;  // generator indices of the validation problems
};

// Reads every problem of the dataset in `dir` (with a progress bar) and splits by problem:
// a `val_fraction` of the problems, chosen by Rng(seed).split("split"), go to validation.
// throws: nerp::Error from the reader (naming the file) or when no sample can be made.
DatasetSplit load_split(const std::string& dir, double val_fraction, std::uint64_t seed,
                        bool show_progress = true);

}  // namespace nerp::train
