#include "plan/frames.h"

#include "graph/observed_cloud.h"

namespace nerp::plan {
namespace {

// (M, 3) translations -> to (rotation only).
Mat rotated_rows(const Mat& rows, const Eigen::Isometry3d& to_from) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = to_from.linear();
  return graph::transformed_points(rows, r);
}

void transform_segments(std::vector<graph::Segment>& segments, const Eigen::Isometry3d& to_from) {
  for (graph::Segment& s : segments) s.points = graph::transformed_points(s.points, to_from);
}

}  // namespace

Perceived transformed(const Perceived& perceived, const Eigen::Isometry3d& to_from) {
  Perceived out = perceived;
  transform_segments(out.current_segments, to_from);
  transform_segments(out.target_segments, to_from);
  for (Mat& c : out.clouds) c = graph::transformed_points(c, to_from);
  for (Mat& c : out.target_clouds) c = graph::transformed_points(c, to_from);
  const Index n = perceived.graph.nodes.rows();
  if (n > 0) {
    out.graph.nodes.leftCols(3) =
        graph::transformed_points(perceived.graph.nodes.leftCols(3), to_from);
    out.graph.nodes.middleCols(3, 3) =
        graph::transformed_points(perceived.graph.nodes.middleCols(3, 3), to_from);
  }
  for (Registration& r : out.registration) {
    r.delta0 = rotated(r.delta0, to_from);
    r.delta = rotated(r.delta, to_from);
  }
  return out;
}

Decision transformed(const Decision& decision, const Eigen::Isometry3d& to_from) {
  Decision out = decision;
  out.delta = rotated(decision.delta, to_from);
  if (decision.proposals.rows() > 0) out.proposals = rotated_rows(decision.proposals, to_from);
  for (Decision::ImaginedStep& st : out.imagined) st.delta = rotated(st.delta, to_from);
  if (decision.placement_points.rows() > 0)
    out.placement_points = graph::transformed_points(decision.placement_points, to_from);
  return out;
}

}  // namespace nerp::plan
