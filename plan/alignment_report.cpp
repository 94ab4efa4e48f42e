#include "plan/alignment_report.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/stats.h"
#include "graph/segmentation_iou.h"
#include "plan/observed_view.h"
#include "sim/dataset_reader.h"
#include "sim/scene.h"

namespace nerp::plan {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// What the renderer says about one view and its segments.
struct ViewTruth {
  std::map<std::int32_t, int> points;  // object id (> 0) -> points of it in the cloud
  std::vector<std::int32_t> owner;     // (segments) majority id of each segment's points
  std::map<std::int32_t, int> count;   // object id -> segments it owns
  int merged = 0;                      // segments holding >= half of two or more objects
};

ViewTruth view_truth(const std::vector<std::int32_t>& ids,
                     const std::vector<graph::Segment>& segments, const char* side) {
  ViewTruth t;
  for (std::int32_t id : ids)
    if (id > 0) t.points[id] += 1;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    std::map<std::int32_t, int> votes;  // id -> points of this segment
    for (std::int32_t i : segments[s].indices) {
      NERP_CHECK(i >= 0 && static_cast<std::size_t>(i) < ids.size(),
                 std::string("score_alignment: ") + side + " segment " + std::to_string(s) +
                     ": index " + std::to_string(i) + " is outside the " +
                     std::to_string(ids.size()) + " ids");
      votes[ids[i]] += 1;
    }
    std::int32_t best = 0;
    int best_votes = -1, halves = 0;
    for (const auto& [id, v] : votes) {
      if (v > best_votes) {  // ties go to the lower id: deterministic
        best = id;
        best_votes = v;
      }
      if (id > 0 && 2 * v >= t.points[id]) ++halves;
    }
    t.owner.push_back(best);
    if (best > 0) t.count[best] += 1;
    if (halves >= 2) ++t.merged;
  }
  return t;
}

}  // namespace

void AlignBenchOptions::validate() const {
  NERP_CHECK(!data.empty(), "--data: expected a dataset folder");
  NERP_CHECK(problems >= 1, "--problems: expected >= 1, got " + std::to_string(problems));
  NERP_CHECK(jobs >= 1 && jobs <= 256, "--jobs: expected 1..256, got " + std::to_string(jobs));
  auto nonneg = [](const char* name, double v) {
    NERP_CHECK(std::isfinite(v) && v >= 0,
               std::string(name) + ": expected a finite value >= 0, got " + std::to_string(v));
  };
  nonneg("--noise", noise.sigma_const);
  nonneg("--noise-quad", noise.sigma_quad);
  NERP_CHECK(noise.dropout >= 0 && noise.dropout < 1,
             "--dropout: expected a probability in [0, 1), got " + std::to_string(noise.dropout));
  segmentation.pcl.validate();
  alignment.validate();
}

ProblemAlignment score_alignment(const std::vector<std::int32_t>& current_ids,
                                 const std::vector<graph::Segment>& current,
                                 const std::vector<std::int32_t>& target_ids,
                                 const std::vector<graph::Segment>& target,
                                 const graph::Alignment& alignment) {
  const ViewTruth now = view_truth(current_ids, current, "current");
  const ViewTruth goal = view_truth(target_ids, target, "target");
  ProblemAlignment r;
  r.segments[0] = static_cast<int>(current.size());
  r.segments[1] = static_cast<int>(target.size());
  r.merged_segments = now.merged + goal.merged;
  for (const ViewTruth* v : {&now, &goal})
    for (const auto& [id, n] : v->count) r.split_segments += n - 1;
  for (const auto& v :
       {graph::segmentation_iou(current_ids, current), graph::segmentation_iou(target_ids, target)})
    for (const auto& o : v) {
      r.iou_sum += o.iou;
      r.iou_count += 1;
    }

  std::map<std::int32_t, bool> correct, in_match;  // object id -> outcome
  for (const auto& [c, t] : alignment.matches) {
    NERP_CHECK(c >= 0 && c < r.segments[0] && t >= 0 && t < r.segments[1],
               "score_alignment: match (" + std::to_string(c) + ", " + std::to_string(t) +
                   ") is outside the " + std::to_string(r.segments[0]) + " x " +
                   std::to_string(r.segments[1]) + " segments");
    const std::int32_t a = now.owner[c], b = goal.owner[t];
    if (a > 0 && a == b) {
      correct[a] = true;
    } else {
      r.wrong_matches += 1;
    }
    if (a > 0) in_match[a] = true;
    if (b > 0) in_match[b] = true;
  }
  for (const auto& [id, n] : now.points) {
    if (!goal.points.count(id)) continue;  // not seen by both renders: nothing to match
    r.objects_seen += 1;
    const bool has_now = now.count.count(id) > 0, has_goal = goal.count.count(id) > 0;
    r.missed_segments += (has_now ? 0 : 1) + (has_goal ? 0 : 1);
    if (correct.count(id)) {
      r.correct += 1;
    } else if (in_match.count(id)) {
      r.wrong += 1;
    } else if (has_now && has_goal) {
      r.unmatched += 1;
    } else {
      r.missed += 1;
    }
  }
  // Objects only one render sees cannot be matched, but a lost segment of them is still a miss.
  for (const auto* v : {&now, &goal}) {
    const ViewTruth& other = v == &now ? goal : now;
    for (const auto& [id, n] : v->points)
      if (!other.points.count(id) && !v->count.count(id)) r.missed_segments += 1;
  }
  return r;
}

AlignmentReport summarize(std::vector<ProblemAlignment> problems) {
  AlignmentReport r;
  r.problems = std::move(problems);
  std::int64_t all_ok = 0, iou_count = 0;
  double iou_sum = 0;
  std::vector<double> render, seg, align;
  for (const auto& p : r.problems) {
    r.objects_seen += p.objects_seen;
    r.correct += p.correct;
    r.wrong += p.wrong;
    r.unmatched += p.unmatched;
    r.missed += p.missed;
    r.wrong_matches += p.wrong_matches;
    r.missed_segments += p.missed_segments;
    r.merged_segments += p.merged_segments;
    r.split_segments += p.split_segments;
    all_ok += p.all_correct() ? 1 : 0;
    iou_sum += p.iou_sum;
    iou_count += p.iou_count;
    render.push_back(p.render_ms);
    seg.push_back(p.segment_ms);
    align.push_back(p.align_ms);
  }
  const auto n = static_cast<double>(r.problems.size());
  r.problem_accuracy = r.problems.empty() ? 0 : static_cast<double>(all_ok) / n;
  r.object_accuracy =
      r.objects_seen ? static_cast<double>(r.correct) / static_cast<double>(r.objects_seen) : 0;
  r.mean_iou = iou_count ? iou_sum / static_cast<double>(iou_count) : 0;
  // No problems, no times: 0 rather than core/stats' error, so that an empty report prints.
  if (!r.problems.empty()) {
    r.render_ms = median(render);
    r.segment_ms = median(seg);
    r.align_ms = median(align);
  }
  return r;
}

namespace {

// One problem end to end; `reader` belongs to the calling thread.
ProblemAlignment evaluate_problem(sim::DatasetReader& reader, std::int64_t i,
                                  const ViewParams& view, const AlignBenchOptions& opts) {
  const sim::Problem p = reader.load(i);
  NERP_CHECK(p.observations.size() >= 2,
             opts.data + ": problem " + std::to_string(p.index) + ": expected an initial and a " +
                 "target observation, found " + std::to_string(p.observations.size()));
  const Rng root = Rng(opts.seed).split(static_cast<std::uint64_t>(p.index));
  graph::ObservedCloud clouds[2];
  auto t0 = Clock::now();
  const char* names[2] = {"current", "target"};
  for (int v = 0; v < 2; ++v) {
    // Each view from its own stored pose: the same pose for a fixed camera (the default).
    const sim::World world = sim::build_world(p.scene, v == 0 ? p.scene.initial : p.scene.target);
    Rng noise = root.split(names[v]);
    clouds[v] = render_view(world, p.observations[v].camera_pose, view, &noise);
    graph::validate(clouds[v],
                    opts.data + ": problem " + std::to_string(p.index) + ": " + names[v] + " view");
  }
  const double render_ms = ms_since(t0);
  t0 = Clock::now();
  const std::vector<graph::Segment> now = graph::segment(clouds[0], opts.segmentation);
  const std::vector<graph::Segment> goal = graph::segment(clouds[1], opts.segmentation);
  const double segment_ms = ms_since(t0);
  t0 = Clock::now();
  const graph::Alignment a = graph::align_segments(now, goal, opts.alignment);
  const double align_ms = ms_since(t0);
  ProblemAlignment r = score_alignment(clouds[0].ids, now, clouds[1].ids, goal, a);
  r.problem = p.index;
  r.objects = p.scene.size();
  r.render_ms = render_ms;
  r.segment_ms = segment_ms;
  r.align_ms = align_ms;
  return r;
}

}  // namespace

AlignmentReport run_alignment_bench(const AlignBenchOptions& opts) {
  opts.validate();
  const auto t_start = Clock::now();
  sim::DatasetReader first(opts.data);
  const std::int64_t n = std::min<std::int64_t>(opts.problems, first.size());
  NERP_CHECK(n > 0, opts.data + ": the dataset holds no problems");
  ViewParams view;
  view.camera = first.manifest().camera;  // already the rendered resolution
  view.render_scale = 1.0;
  view.render.noise = opts.noise;

  std::vector<ProblemAlignment> out(static_cast<std::size_t>(n));
  std::atomic<std::int64_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  ProgressBar bar("align", n);
  const bool was_quiet = ProgressBar::quiet();
  if (!opts.show_progress) ProgressBar::set_quiet(true);
  auto work = [&](sim::DatasetReader& reader) {
    try {
      for (std::int64_t i; (i = next.fetch_add(1)) < n;) {
        out[static_cast<std::size_t>(i)] = evaluate_problem(reader, i, view, opts);
        bar.tick();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;  // the others stop at their next problem
    }
  };
  const int jobs = static_cast<int>(std::min<std::int64_t>(opts.jobs, n));
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<sim::DatasetReader>> readers;  // not thread-safe: one per thread
  for (int j = 1; j < jobs; ++j) readers.push_back(std::make_unique<sim::DatasetReader>(opts.data));
  for (int j = 1; j < jobs; ++j) threads.emplace_back(work, std::ref(*readers[j - 1]));
  work(first);
  for (auto& t : threads) t.join();
  bar.finish();
  ProgressBar::set_quiet(was_quiet);
  if (error) std::rethrow_exception(error);
  AlignmentReport r = summarize(std::move(out));
  r.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return r;
}

std::string format_table(const AlignBenchOptions& o, const AlignmentReport& r) {
  const auto& n = o.noise;
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "align: %zu problems of %s, segmentation %s, depth noise %s (const %.4g m, quad %.4g "
      "m/m^2, dropout %.3g), max_cost %.3g, %d job(s)\n"
      "  problems all correct   %6.1f %%\n"
      "  objects matched        %6.1f %%  (%lld of %lld seen in both views)\n"
      "    wrong pair           %6lld\n"
      "    unmatched            %6lld\n"
      "    missed (no segment)  %6lld\n"
      "  wrong matches          %6lld  (matched segments of different objects)\n"
      "  segmentation IoU       %6.3f   (mean over objects and views)\n"
      "  missed segments        %6lld  (object-views without a segment)\n"
      "  merged segments        %6lld  (holding half of two or more objects)\n"
      "  split segments         %6lld  (an object's segments beyond its first)\n"
      "  time per problem       render %.1f ms, segment %.1f ms, align %.2f ms (medians); "
      "%.1f s wall\n",
      r.problems.size(), o.data.c_str(), graph::to_string(o.segmentation.method).c_str(),
      n.enabled() ? "on" : "off", n.sigma_const, n.sigma_quad, n.dropout, o.alignment.max_cost,
      o.jobs, 100 * r.problem_accuracy, 100 * r.object_accuracy, static_cast<long long>(r.correct),
      static_cast<long long>(r.objects_seen), static_cast<long long>(r.wrong),
      static_cast<long long>(r.unmatched), static_cast<long long>(r.missed),
      static_cast<long long>(r.wrong_matches), r.mean_iou,
      static_cast<long long>(r.missed_segments), static_cast<long long>(r.merged_segments),
      static_cast<long long>(r.split_segments), r.render_ms, r.segment_ms, r.align_ms, r.wall_s);
  return buf;
}

std::string to_json(const AlignBenchOptions& o, const AlignmentReport& r) {
  nlohmann::json j;
  j["nerp_version"] = version_string();
  j["data"] = o.data;
  j["seed"] = o.seed;
  j["segmentation"] = graph::to_string(o.segmentation.method);
  j["noise"] = {{"sigma_const", o.noise.sigma_const},
                {"sigma_quad", o.noise.sigma_quad},
                {"dropout", o.noise.dropout}};
  j["max_cost"] = o.alignment.max_cost;
  j["jobs"] = o.jobs;
  j["summary"] = {{"problems", r.problems.size()},
                  {"problem_accuracy", r.problem_accuracy},
                  {"object_accuracy", r.object_accuracy},
                  {"objects_seen", r.objects_seen},
                  {"correct", r.correct},
                  {"wrong", r.wrong},
                  {"unmatched", r.unmatched},
                  {"missed", r.missed},
                  {"wrong_matches", r.wrong_matches},
                  {"mean_iou", r.mean_iou},
                  {"missed_segments", r.missed_segments},
                  {"merged_segments", r.merged_segments},
                  {"split_segments", r.split_segments},
                  {"median_render_ms", r.render_ms},
                  {"median_segment_ms", r.segment_ms},
                  {"median_align_ms", r.align_ms},
                  {"wall_s", r.wall_s}};
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& p : r.problems)
    rows.push_back({{"problem", p.problem},
                    {"objects", p.objects},
                    {"objects_seen", p.objects_seen},
                    {"correct", p.correct},
                    {"wrong", p.wrong},
                    {"unmatched", p.unmatched},
                    {"missed", p.missed},
                    {"wrong_matches", p.wrong_matches},
                    {"missed_segments", p.missed_segments},
                    {"merged_segments", p.merged_segments},
                    {"split_segments", p.split_segments},
                    {"segments", {p.segments[0], p.segments[1]}},
                    {"mean_iou", p.iou_count ? p.iou_sum / p.iou_count : 0.0},
                    {"render_ms", p.render_ms},
                    {"segment_ms", p.segment_ms},
                    {"align_ms", p.align_ms}});
  j["problems"] = rows;
  return j.dump(2) + "\n";
}

}  // namespace nerp::plan
