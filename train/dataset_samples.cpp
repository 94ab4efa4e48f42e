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

// Object j's stored cloud as a segment (instance_id kept for scoring only): what the planner's
// segmentation would hand to the alignment.
graph::Segment segment_of(const sim::Observation& obs, int j) {
  const Index per = obs.xyz.rows() / obs.num_objects();
  graph::Segment s;
  s.indices.resize(static_cast<std::size_t>(per));
  for (Index i = 0; i < per; ++i) s.indices[i] = static_cast<std::int32_t>(j * per + i);
  s.points = obs.xyz.middleRows(j * per, per);                      // (P, 3)
  s.rgb = obs.rgb.middleRows(j * per, per).cast<float>() / 255.0f;  // (P, 3)
  s.instance_id = obs.instance_ids[j];
  return s;
}

// Where the planner's perception puts object j of one view (table frame): its stored cloud's
// centroid or top (SampleOptions::node_position, as episode.perception.node_position).
Vec3 position(const sim::Observation& obs, int j, const graph::NodePosition& at) {
  return at.of(segment_of(obs, j));
}

// Instance id -> the footprint radius object j's stored cloud shows in one view.
std::map<std::int32_t, float> footprints(const sim::Observation& obs) {
  std::map<std::int32_t, float> out;
  for (int j = 0; j < obs.num_objects(); ++j)
    out[obs.instance_ids[j]] = segment_of(obs, j).footprint_radius();
  return out;
}

// Instance id -> position of that object in one view.
std::map<std::int32_t, Vec3> positions(const sim::Observation& obs, const graph::NodePosition& at) {
  std::map<std::int32_t, Vec3> out;
  for (int j = 0; j < obs.num_objects(); ++j) out[obs.instance_ids[j]] = position(obs, j, at);
  return out;
}

std::vector<graph::ObjectDescriptor> describe_all(const sim::Observation& obs,
                                                  const graph::ObjectDescriptorParams& params) {
  std::vector<graph::ObjectDescriptor> out;
  for (int j = 0; j < obs.num_objects(); ++j)
    out.push_back(graph::describe_object(segment_of(obs, j), params));
  return out;
}

CoreSample labelled(const sim::Problem& problem, std::size_t k, Mat nodes, std::int32_t selected,
                    std::vector<std::int32_t> objects, std::vector<float> observed_radius) {
  CoreSample s;
  s.nodes = std::move(nodes);
  s.observed_radius = std::move(observed_radius);
  s.selected = selected;
  s.step = static_cast<std::int32_t>(k);
  s.objects = std::move(objects);
  // Footprints for storage targets (data.storage_target), when the problem has its shapes (a
  // hand-made problem may give only the views; storage_region then refuses the sample).
  const auto& shapes = problem.scene.shapes;
  const bool sized = std::all_of(s.objects.begin(), s.objects.end(), [&](std::int32_t o) {
    return o >= 0 && static_cast<std::size_t>(o) < shapes.size();
  });
  if (sized)
    for (const std::int32_t o : s.objects)
      s.radius.push_back(static_cast<float>(shapes[static_cast<std::size_t>(o)].radius));
  s.table_half = {static_cast<float>(problem.scene.table.half_x()),
                  static_cast<float>(problem.scene.table.half_y())};
  s.delta = problem.steps[k].translation.cast<float>();
  s.goal = problem.steps[k].to_goal ? 1.0f : 0.0f;
  s.problem = problem.index;
  return s;
}

}  // namespace

SampleAlignment parse_sample_alignment(const std::string& name, const std::string& what) {
  if (name == "oracle") return SampleAlignment::kOracle;
  if (name == "features") return SampleAlignment::kFeatures;
  throw Error(what + ": expected one of oracle, features, got '" + name + "'");
}

std::string to_string(SampleAlignment a) {
  return a == SampleAlignment::kOracle ? "oracle" : "features";
}

void append_samples(const sim::Problem& problem, std::vector<CoreSample>& out, SampleStats& stats,
                    const SampleOptions& options) {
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
  const bool features = options.alignment == SampleAlignment::kFeatures;
  if (features) options.features.validate();
  const sim::Observation& target_view = problem.observations[1];
  const auto target = positions(target_view, options.node_position);
  // The target's descriptors are the same for every step.
  const std::vector<graph::ObjectDescriptor> target_desc =
      features ? describe_all(target_view, options.features.descriptor)
               : std::vector<graph::ObjectDescriptor>{};
  for (std::size_t k = 0; k < steps; ++k) {
    const sim::Observation& view = problem.observations[k == 0 ? 0 : 2 + (k - 1)];
    const auto now = positions(view, options.node_position);
    const std::int32_t moved = problem.steps[k].object + 1;  // instance id of the moved object
    if (!now.count(moved) || !target.count(moved)) {
      stats.unseen_moved += 1;
      continue;
    }
    if (!features) {
      std::vector<std::int32_t> ids;  // seen in both views, ascending
      for (const auto& [id, c] : now)
        if (target.count(id)) ids.push_back(id);
      Mat nodes(static_cast<Index>(ids.size()), 6);  // (n, 6)
      const auto seen = footprints(view);
      std::vector<float> radius;  // (n)
      for (std::size_t i = 0; i < ids.size(); ++i) {
        nodes.block<1, 3>(static_cast<Index>(i), 0) = now.at(ids[i]).transpose();
        nodes.block<1, 3>(static_cast<Index>(i), 3) = target.at(ids[i]).transpose();
        radius.push_back(seen.at(ids[i]));
      }
      const auto sel = std::find(ids.begin(), ids.end(), moved) - ids.begin();
      for (std::int32_t& id : ids) id -= 1;  // instance id k + 1 is scene object k
      out.push_back(labelled(problem, k, std::move(nodes), static_cast<std::int32_t>(sel),
                             std::move(ids), std::move(radius)));
      stats.samples += 1;
      continue;
    }
    const graph::Alignment a = graph::align(describe_all(view, options.features.descriptor),
                                            target_desc, options.features);
    Mat nodes(static_cast<Index>(a.matches.size()), 6);  // (n, 6) in match order
    std::int32_t selected = -1;
    std::vector<std::int32_t> objects(a.matches.size());
    std::vector<float> radius(a.matches.size());  // (n)
    bool moved_mismatched = false;
    std::int64_t mismatched = 0;
    for (std::size_t i = 0; i < a.matches.size(); ++i) {
      const auto [c, t] = a.matches[i];
      const std::int32_t id_now = view.instance_ids[c], id_target = target_view.instance_ids[t];
      const graph::Segment now_seg = segment_of(view, c);
      nodes.block<1, 3>(static_cast<Index>(i), 0) = options.node_position.of(now_seg).transpose();
      nodes.block<1, 3>(static_cast<Index>(i), 3) =
          position(target_view, t, options.node_position).transpose();
      objects[i] = id_now - 1;
      radius[i] = now_seg.footprint_radius();
      if (id_now != id_target) mismatched += 1;
      if (id_now == moved) {
        selected = static_cast<std::int32_t>(i);
        moved_mismatched = id_target != moved;
      }
    }
    if (selected < 0) {
      stats.unmatched_moved += 1;
    } else if (moved_mismatched) {
      stats.mismatched_moved += 1;
    } else {
      out.push_back(
          labelled(problem, k, std::move(nodes), selected, std::move(objects), std::move(radius)));
      stats.samples += 1;
      stats.mismatched_nodes += mismatched;
    }
  }
}

DatasetSplit load_split(const std::string& dir, double val_fraction, std::uint64_t seed,
                        bool show_progress, const SampleOptions& options) {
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
      append_samples(p, val.count(i) ? out.val : out.train, out.stats, options);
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
