#include "graph/segmentation.h"

#include "core/error.h"

namespace nerp::graph {

SegmentationMethod parse_segmentation_method(const std::string& name, const std::string& what) {
  if (name == "oracle") return SegmentationMethod::kOracle;
  if (name == "pcl") return SegmentationMethod::kPcl;
  throw Error(what + ": expected one of oracle, pcl, got '" + name + "'");
}

std::string to_string(SegmentationMethod method) {
  return method == SegmentationMethod::kOracle ? "oracle" : "pcl";
}

SegmentationParams SegmentationParams::from_config(const Config& section) {
  SegmentationParams p;
  p.method = parse_segmentation_method(section.get_string("method", "pcl", {"oracle", "pcl"}));
  p.oracle_min_points = section.get_int("oracle_min_points", p.oracle_min_points, 1);
  p.pcl = PclSegmentationParams::from_config(section.section("pcl"));
  return p;
}

std::vector<Segment> segment(const ObservedCloud& cloud, const SegmentationParams& params) {
  if (params.method == SegmentationMethod::kOracle)
    return segment_oracle(cloud, params.oracle_min_points);
  return segment_pcl(cloud, params.pcl);
}

}  // namespace nerp::graph
