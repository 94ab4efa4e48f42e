#pragma once
// Training samples from a nerp dataset (sim/dataset_reader.h): one CoreSample per expert step,
// built from the *observed* clouds (partial views, oracle segmentation), not from ground truth.
//
// For expert step k of a successful problem: the current view is the one before the step
// (the initial view for k = 0, else the view after step k - 1), the target view is the
// problem's target view. V_i is [position now, position in the target] (centroid or top). Labels:
// the moved object's node, the expert's translation δ̄, and y_r = 1 for a goal move, 0 for a storage
// move.
//
// Which current object is which target object (SampleOptions::alignment):
//  - oracle:   the renderer's instance ids; nodes are the objects seen in both views, in id order;
//  - features: what the planner does (paper IV-A): every stored object cloud (xyz + rgb) is a
//              segment, graph::align_segments pairs current with target segments by descriptor,
//              and nodes follow its matches (ascending current segment, i.e. id order). A step
//              whose moved object is left unmatched or paired with another object's target
//              cloud is skipped and counted; other mispaired nodes stay (the planner would see
//              them too) and are counted.
#include <cstdint>
#include <string>
#include <vector>

#include "graph/alignment.h"
#include "graph/scene_graph.h"
#include "sim/dataset_problem.h"
#include "train/core_sample.h"

namespace nerp::train {

enum class SampleAlignment { kOracle, kFeatures };

// "oracle" or "features"; throws nerp::Error naming `what` and the choices otherwise.
SampleAlignment parse_sample_alignment(const std::string& name, const std::string& what);
std::string to_string(SampleAlignment a);

struct SampleOptions {
  SampleAlignment alignment = SampleAlignment::kOracle;
  graph::AlignmentParams features;  // used by kFeatures
  // p_t, p_T of a node as the planner's perception places them (data.node_position,
  // data.top_band; episode.perception.node_position): centroid (the paper's) or top.
  graph::NodePosition node_position;
};

struct SampleStats {
  std::int64_t problems = 0;         // problems read
  std::int64_t failed_problems = 0;  // expert did not succeed: not used
  std::int64_t samples = 0;          // samples made
  std::int64_t unseen_moved = 0;     // steps skipped: the moved object not seen in both views
  // features only:
  std::int64_t unmatched_moved = 0;   // steps skipped: the moved object's cloud left unmatched
  std::int64_t mismatched_moved = 0;  // steps skipped: ... paired with another object's cloud
  std::int64_t mismatched_nodes = 0;  // nodes of kept samples that pair two different objects
};

// Appends the samples of one problem to `out`.
//   throws: nerp::Error when the problem has fewer than 2 + steps observations.
void append_samples(const sim::Problem& problem, std::vector<CoreSample>& out, SampleStats& stats,
                    const SampleOptions& options = {});

struct DatasetSplit {
  std::vector<CoreSample> train, val;
  SampleStats stats;
  std::vector<std::int64_t> val_problems;  // generator indices of the validation problems
};

// Reads every problem of the dataset in `dir` (with a progress bar) and splits by problem:
// a `val_fraction` of the problems, chosen by Rng(seed).split("split"), go to validation.
// throws: nerp::Error from the reader (naming the file) or when no sample can be made.
DatasetSplit load_split(const std::string& dir, double val_fraction, std::uint64_t seed,
                        bool show_progress = true, const SampleOptions& options = {});

}  // namespace nerp::train
