#include "train/dataset_samples.h"

#include <algorithm>
#include <map>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "core/rng.h"
#include "sim/dataset_reader.h"

namespace nerp::train {
namespace {

// Instance id -> centroid (table frame) of that object's resampled cloud in one view.
std::map<std::int32_t, Vec3> centroids(const sim::Observation& obs) {
  std::map<std::int32_t, Vec3> out;
  const int k = obs.num_objects();
  if (k == 0) return out;
  const Index per = obs.xyz.rows() / k;
  for (int j = 0; j < k; ++j)
    out[obs.instance_ids[j]] = obs.xyz.middleRows(j * per, per).colwise().mean().transpose();
  return out;
}

}  // namespace

void append_samples(const sim::Problem& problem, std::vector<CoreSample>& out, SampleStats& stats) {
  stats.problems += 1;
  if (!problem.success) {
    stats.failed_problems += 1;
    return;
  }
  const std::size_t steps = problem.steps.size();
  NERP_CHECK(problem.observations.size() >= 2 + steps,
             "problem " + std::to_string(problem.index) + ": " +
                 std::to_string(problem.observations.size()) + " observations for " +
                 std::to_string(steps) + " expert steps, expected " + std::to_string(2 + steps));
  const auto target = centroids(problem.observations[1]);
  for (std::size_t k = 0; k < steps; ++k) {
    const auto now = centroids(problem.observations[k == 0 ? 0 : 2 + (k - 1)]);
    std::vector<std::int32_t> ids;  // seen in both views, ascending
    for (const auto& [id, c] : now)
      if (target.count(id)) ids.push_back(id);
    const std::int32_t moved = problem.steps[k].object + 1;  // instance id of the moved object
    const auto it = std::find(ids.begin(), ids.end(), moved);
    if (it == ids.end()) {
      stats.unseen_moved += 1;
      continue;
    }
    CoreSample s;
    s.nodes.resize(static_cast<Index>(ids.size()), 6);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      s.nodes.block<1, 3>(static_cast<Index>(i), 0) = now.at(ids[i]).transpose();
      s.nodes.block<1, 3>(static_cast<Index>(i), 3) = target.at(ids[i]).transpose();
    }
    s.selected = static_cast<std::int32_t>(it - ids.begin());
    s.delta = problem.steps[k].translation.cast<float>();
    s.goal = problem.steps[k].to_goal ? 1.0f : 0.0f;
    s.problem = problem.index;
    out.push_back(std::move(s));
    stats.samples += 1;
  }
}

DatasetSplit load_split(const std::string& dir, double val_fraction, std::uint64_t seed,
                        bool show_progress) {
  NERP_CHECK(val_fraction >= 0 && val_fraction < 1,
             "val_fraction must be in [0, 1), got " + std::to_string(val_fraction));
  sim::DatasetReader reader(dir);
  const std::int64_t n = reader.size();
  NERP_CHECK(n > 0, dir + ": the dataset holds no problems");
  std::vector<std::int64_t> order(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) order[i] = i;
  Rng split = Rng(seed).split("split");
  split.shuffle(order);
  const std::size_t n_val = static_cast<std::size_t>(val_fraction * static_cast<double>(n));
  const std::set<std::int64_t> val(order.begin(), order.begin() + n_val);

  DatasetSplit out;
  ProgressBar bar("samples", n);
  if (!show_progress) ProgressBar::set_quiet(true);
  for (std::int64_t i = 0; i < n; ++i) {
    // Failed problems are skipped from their summary, without loading their clouds.
    if (!reader.summary(i).success) {
      out.stats.problems += 1;
      out.stats.failed_problems += 1;
    } else {
      const sim::Problem p = reader.load(i);
      append_samples(p, val.count(i) ? out.val : out.train, out.stats);
      if (val.count(i)) out.val_problems.push_back(p.index);
    }
    bar.tick();
  }
  bar.finish();
  NERP_CHECK(!out.train.empty(),
             dir + ": no training samples could be made from " + std::to_string(n) + " problems (" +
                 std::to_string(out.stats.failed_problems) + " failed by the expert)");
  return out;
}

}  // namespace nerp::train
