// The alignment accuracy report (plan/alignment_report.h): scoring of hand-made segmentations
// and alignments, and a small end-to-end run on a generated dataset.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "graph/segment.h"
#include "plan/alignment_report.h"
#include "sim/datagen_run.h"

namespace nerp {
namespace {

namespace fs = std::filesystem;

// A segment over the given rows; only the indices matter for scoring.
graph::Segment seg(std::vector<std::int32_t> rows) {
  graph::Segment s;
  s.indices = std::move(rows);
  return s;
}

graph::Alignment matches(std::vector<std::pair<int, int>> m) {
  graph::Alignment a;
  a.matches = std::move(m);
  return a;
}

// Objects 1, 2, 3 (ids), the table 0.
const std::vector<std::int32_t> kIds{0, 0, 1, 1, 1, 2, 2, 2, 3, 3};

TEST(AlignmentReport, PerfectSegmentationAndPairingIsAllCorrect) {
  const std::vector<graph::Segment> now{seg({2, 3, 4}), seg({5, 6, 7}), seg({8, 9})};
  // The target lists the objects in another order.
  const std::vector<graph::Segment> goal{seg({8, 9}), seg({2, 3, 4}), seg({5, 6, 7})};
  const auto r = plan::score_alignment(kIds, now, kIds, goal, matches({{0, 1}, {1, 2}, {2, 0}}));
  EXPECT_EQ(r.objects_seen, 3);
  EXPECT_EQ(r.correct, 3);
  EXPECT_EQ(r.wrong_matches, 0);
  EXPECT_EQ(r.missed_segments, 0);
  EXPECT_EQ(r.merged_segments, 0);
  EXPECT_EQ(r.split_segments, 0);
  EXPECT_DOUBLE_EQ(r.iou_sum / r.iou_count, 1.0);
  EXPECT_TRUE(r.all_correct());
  // Swapping two pairs makes both objects wrong.
  const auto s = plan::score_alignment(kIds, now, kIds, goal, matches({{0, 1}, {1, 0}, {2, 2}}));
  EXPECT_EQ(s.correct, 1);
  EXPECT_EQ(s.wrong, 2);
  EXPECT_EQ(s.wrong_matches, 2);
  EXPECT_FALSE(s.all_correct());
}

TEST(AlignmentReport, MergedMissedAndUnmatchedObjectsAreCounted) {
  // Current view: objects 2 and 3 merged into one segment (majority 2); a table fragment.
  const std::vector<graph::Segment> now{seg({2, 3, 4}), seg({5, 6, 7, 8, 9}), seg({0, 1})};
  const std::vector<graph::Segment> goal{seg({2, 3, 4}), seg({5, 6, 7}), seg({8, 9})};
  // Object 1 paired correctly; the merged segment left unmatched.
  const auto r = plan::score_alignment(kIds, now, kIds, goal, matches({{0, 0}}));
  EXPECT_EQ(r.objects_seen, 3);
  EXPECT_EQ(r.correct, 1);
  EXPECT_EQ(r.unmatched, 1);  // object 2: segments in both views, none matched
  EXPECT_EQ(r.missed, 1);     // object 3: no segment of its own in the current view
  EXPECT_EQ(r.missed_segments, 1);
  EXPECT_EQ(r.merged_segments, 1);
  EXPECT_FALSE(r.all_correct());
  // A table fragment paired with an object is a wrong match that leaves that object wrong.
  const auto s = plan::score_alignment(kIds, now, kIds, goal, matches({{0, 0}, {2, 2}}));
  EXPECT_EQ(s.wrong_matches, 1);
  EXPECT_EQ(s.wrong, 1);
  EXPECT_EQ(s.missed, 0);
  // IoU: object 1 perfect in both views; in the merged view 2 scores 3/5 and 3 scores 2/5.
  EXPECT_NEAR(r.iou_sum, 1 + 0.6 + 0.4 + 3, 1e-12);
  EXPECT_EQ(r.iou_count, 6);
  // An object that one render does not see is not counted.
  std::vector<std::int32_t> hidden = kIds;
  hidden[8] = hidden[9] = 0;
  const auto h = plan::score_alignment(kIds, now, hidden, {seg({2, 3, 4}), seg({5, 6, 7})},
                                       matches({{0, 0}, {1, 1}}));
  EXPECT_EQ(h.objects_seen, 2);
  EXPECT_EQ(h.correct, 2);
  EXPECT_THROW(plan::score_alignment(kIds, {seg({10})}, kIds, goal, matches({})), Error);
}

TEST(AlignmentReport, AnObjectCutIntoPiecesCountsEachExtraPiece) {
  // Current view: object 1 in two segments (a mug and its handle), object 2 in three.
  const std::vector<graph::Segment> now{seg({2, 3}), seg({4}),    seg({5}),   seg({6}),
                                        seg({7}),    seg({8, 9}), seg({0, 1})};
  const std::vector<graph::Segment> goal{seg({2, 3, 4}), seg({5, 6, 7}), seg({8, 9})};
  const auto r = plan::score_alignment(kIds, now, kIds, goal, matches({{0, 0}, {2, 1}, {5, 2}}));
  EXPECT_EQ(r.split_segments, 1 + 2);
  EXPECT_EQ(r.merged_segments, 0);
  EXPECT_EQ(r.correct, 3);  // the larger pieces are matched to their objects
  EXPECT_EQ(plan::summarize({r, r}).split_segments, 6);
}

TEST(AlignmentReport, SummaryTotalsAndShares) {
  plan::ProblemAlignment a, b;
  a.objects_seen = 3;
  a.correct = 3;
  a.iou_sum = 6;
  a.iou_count = 6;
  a.segment_ms = 1;
  b.objects_seen = 2;
  b.correct = 1;
  b.wrong = 1;
  b.wrong_matches = 1;
  b.iou_sum = 2;
  b.iou_count = 4;
  b.segment_ms = 3;
  const auto r = plan::summarize({a, b});
  EXPECT_DOUBLE_EQ(r.problem_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(r.object_accuracy, 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.mean_iou, 8.0 / 10.0);
  EXPECT_DOUBLE_EQ(r.segment_ms, 2.0);
  EXPECT_EQ(r.wrong_matches, 1);
}

TEST(AlignmentReport, EndToEndOnAGeneratedDataset) {
  const fs::path dir =
      fs::temp_directory_path() / ("nerp-align-report-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Config cfg = Config::parse(
      "seed: 3\nproblems: 4\nscene: {num_objects: 3}\n"
      "datagen: {problems_per_shard: 4, points_per_object: 32, render_scale: 0.5}\n",
      "test.yaml");
  const sim::DatagenParams p = sim::DatagenParams::from_config(cfg);
  sim::DatagenRunOptions run;
  run.out_dir = dir.string();
  run.progress_bar = false;
  sim::run_datagen(p, run);

  plan::AlignBenchOptions o;
  o.data = dir.string();
  o.segmentation.method = graph::SegmentationMethod::kOracle;
  o.problems = 4;
  o.show_progress = false;
  const auto r = plan::run_alignment_bench(o);
  ASSERT_EQ(r.problems.size(), 4u);
  EXPECT_GE(r.objects_seen, 8);  // 12 objects; the camera may miss a few
  // The oracle's segments are the renderer's objects: perfect IoU, nothing missed or merged.
  EXPECT_DOUBLE_EQ(r.mean_iou, 1.0);
  EXPECT_EQ(r.missed_segments, 0);
  EXPECT_EQ(r.merged_segments, 0);
  EXPECT_EQ(r.missed, 0);
  EXPECT_EQ(r.correct + r.wrong + r.unmatched, r.objects_seen);
  EXPECT_GT(r.object_accuracy, 0.5);
  // Deterministic whatever the number of workers.
  o.jobs = 2;
  const auto r2 = plan::run_alignment_bench(o);
  EXPECT_EQ(r2.correct, r.correct);
  EXPECT_EQ(r2.wrong_matches, r.wrong_matches);
  for (std::size_t i = 0; i < r.problems.size(); ++i)
    EXPECT_EQ(r2.problems[i].problem, r.problems[i].problem);
  // pcl on the same views (this also runs libpcl's RANSAC inside an executable that links
  // the simulator: see graph/CMakeLists.txt on symbol interposition).
  o.segmentation.method = graph::SegmentationMethod::kPcl;
  o.noise.sigma_const = 0.001;
  const auto rp = plan::run_alignment_bench(o);
  EXPECT_EQ(rp.objects_seen, r.objects_seen);
  EXPECT_GT(rp.mean_iou, 0.8);
  EXPECT_LT(rp.mean_iou, 1.0);  // the crop above the table costs every object its bottom
  EXPECT_GT(rp.object_accuracy, 0.5);
  // Noise must come with its parameters in range.
  o.noise.sigma_const = -1;
  EXPECT_THROW(plan::run_alignment_bench(o), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nerp
