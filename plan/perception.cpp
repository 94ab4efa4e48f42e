#include "plan/perception.h"

#include <map>
#include <string>

#include "core/error.h"

namespace nerp::plan {
namespace {

// The instance id most of the segment's points carry (ids > 0 only), or -1 when the cloud has
// no ids or the segment lies on the table/background only.
int majority_id(const graph::Segment& s, const graph::ObservedCloud& cloud) {
  if (!cloud.has_ids()) return -1;
  std::map<std::int32_t, int> votes;
  for (const std::int32_t i : s.indices)
    if (cloud.ids[static_cast<std::size_t>(i)] > 0) ++votes[cloud.ids[static_cast<std::size_t>(i)]];
  int best = -1, count = 0;
  for (const auto& [id, n] : votes)
    if (n > count) best = id, count = n;
  return best;
}

// Oracle alignment: a current and a target segment are the same object when their majority
// instance ids agree. Cost 0 for such pairs, 1 otherwise (the cost matrix is only for
// diagnostics). When segmentation splits an object, the first segment of each side pairs up.
graph::Alignment align_by_id(const std::vector<int>& current_ids,
                             const std::vector<int>& target_ids) {
  graph::Alignment a;
  const auto nt = static_cast<Index>(current_ids.size()),
             nT = static_cast<Index>(target_ids.size());
  a.cost = MatD::Ones(nt, nT);
  std::vector<bool> target_used(target_ids.size(), false);
  for (Index i = 0; i < nt; ++i) {
    int match = -1;
    for (Index j = 0; j < nT; ++j) {
      if (current_ids[i] > 0 && current_ids[i] == target_ids[j]) {
        a.cost(i, j) = 0;
        if (match < 0 && !target_used[j]) match = static_cast<int>(j);
      }
    }
    if (match >= 0) {
      target_used[match] = true;
      a.matches.emplace_back(static_cast<int>(i), match);
    } else {
      a.unmatched_current.push_back(static_cast<int>(i));
    }
  }
  for (Index j = 0; j < nT; ++j)
    if (!target_used[j]) a.unmatched_target.push_back(static_cast<int>(j));
  return a;
}

}  // namespace

bool needs_instance_ids(const PerceptionParams& params) {
  return params.segmentation.method == graph::SegmentationMethod::kOracle ||
         params.alignment == AlignmentMethod::kOracle;
}

PerceptionParams PerceptionParams::from_config(const Config& section) {
  PerceptionParams p;
  p.segmentation = graph::SegmentationParams::from_config(section.section("segmentation"));
  p.alignment = section.get_string("alignment", "features", {"oracle", "features"}) == "oracle"
                    ? AlignmentMethod::kOracle
                    : AlignmentMethod::kFeatures;
  p.node_position.kind =
      section.get_string("node_position", "centroid", {"centroid", "top"}) == "top"
          ? graph::NodePosition::Kind::kTop
          : graph::NodePosition::Kind::kCentroid;
  p.node_position.top_band = section.get_double("top_band", p.node_position.top_band, 0.0, 1.0);
  p.registration = RegistrationParams::from_config(section.section("registration"));
  p.features = graph::AlignmentParams::from_config(section.section("features"), p.features);
  // Read only when given, so that the resolved dumps (and fingerprints) of configs without
  // them hold.
  if (section.has("table"))
    p.table = section.get_string("table", "true", {"estimated", "true"}) == "true"
                  ? TableSource::kTrue
                  : TableSource::kEstimated;
  if (section.has("table_estimate"))
    p.table_estimate = graph::TableEstimateParams::from_config(section.section("table_estimate"));
  return p;
}

double Perceived::error() const {
  double e = 0;
  for (int i = 0; i < num_nodes(); ++i) e += graph::planar_offset(graph.nodes, i);
  return e;
}

PerceivedTarget perceive_target(const graph::ObservedCloud& target, const PerceptionParams& params,
                                const ViewGeometry* view) {
  graph::validate(target, "perceive: target view", needs_instance_ids(params));
  PerceivedTarget t;
  t.segments = graph::segment(target, params.segmentation);
  for (const auto& s : t.segments) t.ids.push_back(majority_id(s, target));
  if (view && params.registration.enabled) t.image = make_label_image(target, t.segments, *view);
  return t;
}

Perceived perceive(const graph::ObservedCloud& current, const PerceivedTarget& target,
                   const PerceptionParams& params, const ViewGeometry* view) {
  graph::validate(current, "perceive: current view", needs_instance_ids(params));
  Perceived out;
  out.current_segments = graph::segment(current, params.segmentation);
  out.target_segments = target.segments;
  std::vector<int> current_ids;  // majority instance id per segment (-1: none)
  for (const auto& s : out.current_segments) current_ids.push_back(majority_id(s, current));

  if (params.alignment == AlignmentMethod::kOracle)
    out.alignment = align_by_id(current_ids, target.ids);
  else
    out.alignment =
        graph::align_segments(out.current_segments, out.target_segments, params.features);
  out.graph = graph::build_scene_graph(out.current_segments, out.target_segments, out.alignment,
                                       params.node_position);
  for (int i = 0; i < out.num_nodes(); ++i) {
    const auto cs =
        static_cast<std::size_t>(out.graph.current_segment[static_cast<std::size_t>(i)]);
    const auto ts = static_cast<std::size_t>(out.graph.target_segment[static_cast<std::size_t>(i)]);
    out.clouds.push_back(out.current_segments[cs].points);
    out.target_clouds.push_back(out.target_segments[ts].points);
    // Instance id k + 1 is scene object k (sim::build_world).
    out.node_object.push_back(current_ids[cs] > 0 ? current_ids[cs] - 1 : -1);
  }
  if (view && target.image && params.registration.enabled && out.num_nodes() > 0) {
    const LabelImage image = make_label_image(current, out.current_segments, *view);
    for (int i = 0; i < out.num_nodes(); ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const Vec3 p_t = out.graph.nodes.block<1, 3>(i, 0).transpose();
      const Vec3 p_T = out.graph.nodes.block<1, 3>(i, 3).transpose();
      const Registration r = register_translation(
          image, out.graph.current_segment[ii], out.clouds[ii], *target.image,
          out.graph.target_segment[ii], out.target_clouds[ii], p_T - p_t, params.registration);
      out.graph.nodes.block<1, 3>(i, 3) = (p_t + r.delta).transpose();
      out.registration.push_back(r);
    }
  }
  return out;
}

namespace {
// The planner's table from an estimate (thickness stays the simulator's).
void set_estimate(PerceivedTable& t, const graph::TableEstimate& e) {
  t.spec.size_x = e.size_x;
  t.spec.size_y = e.size_y;
  t.frame_from_table = e.frame_from_table;
  t.inliers = e.inliers;
}
}  // namespace

PerceivedTable perceive_table(const graph::ObservedCloud& cloud,
                              const std::optional<Eigen::Matrix3d>& base_from_cloud,
                              const PerceptionParams& params, const std::string& what) {
  graph::validate(cloud, what);
  std::optional<Eigen::Vector3d> up, forward;  // the base's z and x in the cloud's frame
  if (base_from_cloud) {
    up = base_from_cloud->transpose().col(2);
    forward = base_from_cloud->transpose().col(0);
  }
  graph::TableEstimate e;
  try {
    e = graph::estimate_table(cloud.points, up, params.table_estimate, forward);
  } catch (const Error& err) {
    throw Error(what + ": " + err.what());
  }
  PerceivedTable t;
  set_estimate(t, e);
  return t;
}

bool cover_resting_objects(PerceivedTable& table, const std::vector<graph::Segment>& segments,
                           const PerceptionParams& params) {
  if (!params.table_estimate.cover_objects) return false;
  const graph::TableEstimate before{table.frame_from_table, table.spec.size_x, table.spec.size_y,
                                    table.inliers};
  const graph::TableEstimate after = graph::cover_resting(before, segments, params.table_estimate);
  // cover_resting moves the frame only when a side grows.
  if (after.size_x == before.size_x && after.size_y == before.size_y) return false;
  set_estimate(table, after);
  return true;
}

Perceived perceive(const graph::ObservedCloud& current, const graph::ObservedCloud& target,
                   const PerceptionParams& params) {
  return perceive(current, perceive_target(target, params), params);
}

}  // namespace nerp::plan
