#pragma once
// `nerp bench align`: how often perception (segmentation + descriptors + Hungarian alignment,
// paper IV-A) pairs every object of the current view with itself in the target view.
//
// Each dataset problem's true world is rebuilt at its initial and its target poses and rendered
// from the problem's camera poses (whole frames with the table, optionally with depth noise);
// the chosen segmentation and graph::align_segments run on those clouds, and the result is
// scored against the renderer's instance ids, which perception itself never reads:
//  - a segment's true object is the majority instance id of its points (0: a table fragment);
//  - an object counts when both renders see at least one of its points; it is
//      correct    when a match pairs a segment of it with a segment of it,
//      wrong      when not, but one of its segments is matched (to another object's segment),
//      unmatched  when it has segments in both views but none of them is matched,
//      missed     when one view has no segment of it (segmentation lost or merged it);
//  - a segment is merged when it holds at least half the points of two or more objects;
//  - an object is split when it owns (is the majority object of) two or more segments of a
//    view, each extra segment counted (a mug's handle cut off from its body).
#include <cstdint>
#include <string>
#include <vector>

#include "graph/alignment.h"
#include "graph/segmentation.h"
#include "sim/camera.h"

namespace nerp::plan {

struct AlignBenchOptions {
  std::string data;                        // dataset folder (nerp datagen)
  graph::SegmentationParams segmentation;  // method oracle | pcl and its settings
  graph::AlignmentParams alignment;
  sim::DepthNoise noise;   // depth noise of the re-rendered views (off by default)
  int problems = 200;      // the first N stored problems (fewer if the dataset is smaller)
  int jobs = 1;            // worker threads, each with its own reader and worlds
  std::uint64_t seed = 0;  // noise of problem i: Rng(seed).split(i).split("current"|"target")
  bool show_progress = true;

  void validate() const;  // throws nerp::Error naming the option
};

// The outcome of one problem (both views). The object counts partition objects_seen.
struct ProblemAlignment {
  std::int64_t problem = 0;  // generator index
  int objects = 0;           // in the scene
  int objects_seen = 0;      // seen by both renders
  int correct = 0, wrong = 0, unmatched = 0, missed = 0;
  int wrong_matches = 0;     // matches whose two segments belong to different objects
  int missed_segments = 0;   // (object, view) pairs with no segment of that object
  int merged_segments = 0;   // in both views
  int split_segments = 0;    // in both views: segments beyond the first that an object owns
  int segments[2] = {0, 0};  // current, target
  double iou_sum = 0;        // segmentation IoU summed over the (object, view) pairs ...
  int iou_count = 0;         // ... of the objects each render sees
  double render_ms = 0, segment_ms = 0, align_ms = 0;  // wall time of this problem's stages

  // Every object seen in both views correct and no match pairing two different objects.
  bool all_correct() const { return correct == objects_seen && wrong_matches == 0; }
};

// Scores an alignment of `current` with `target` segments against the renderer's ids.
//   current_ids: (N_t) ids of the current cloud, target_ids: (N_T) of the target cloud
//                (0 = table, > 0 objects); every segment index within its cloud.
//   ensures: the object and segment counts and the IoU sums of ProblemAlignment; its times,
//            problem and objects are left to the caller.
ProblemAlignment score_alignment(const std::vector<std::int32_t>& current_ids,
                                 const std::vector<graph::Segment>& current,
                                 const std::vector<std::int32_t>& target_ids,
                                 const std::vector<graph::Segment>& target,
                                 const graph::Alignment& alignment);

struct AlignmentReport {
  std::vector<ProblemAlignment> problems;  // in dataset order
  std::int64_t objects_seen = 0, correct = 0, wrong = 0, unmatched = 0, missed = 0;
  std::int64_t wrong_matches = 0, missed_segments = 0, merged_segments = 0, split_segments = 0;
  double problem_accuracy = 0;                         // share of problems with all_correct()
  double object_accuracy = 0;                          // correct / objects_seen
  double mean_iou = 0;                                 // over every (object, view) pair
  double render_ms = 0, segment_ms = 0, align_ms = 0;  // medians per problem
  double wall_s = 0;
};

// Totals, shares and medians of `problems`.
AlignmentReport summarize(std::vector<ProblemAlignment> problems);

// Runs the benchmark. throws: nerp::Error from the options, the reader (naming the file) or a
// problem whose render is empty.
AlignmentReport run_alignment_bench(const AlignBenchOptions& opts);

// The printed table, and the JSON written by --out (options, seed, version, totals and every
// problem's counts).
std::string format_table(const AlignBenchOptions& opts, const AlignmentReport& r);
std::string to_json(const AlignBenchOptions& opts, const AlignmentReport& r);

}  // namespace nerp::plan
