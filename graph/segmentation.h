#pragma once
// The segmentation methods by name, as configs and the CLI choose them.
#include <string>
#include <vector>

#include "graph/observed_cloud.h"
#include "graph/segment.h"
#include "graph/segment_oracle.h"
#include "graph/segment_pcl.h"

namespace nerp::graph {

enum class SegmentationMethod { kOracle, kPcl };

// "oracle" or "pcl"; throws nerp::Error naming `what` and the choices otherwise.
SegmentationMethod parse_segmentation_method(const std::string& name,
                                             const std::string& what = "segmentation.method");
std::string to_string(SegmentationMethod method);

struct SegmentationParams {
  SegmentationMethod method = SegmentationMethod::kPcl;
  int oracle_min_points = 1;  // oracle: objects with fewer visible points are dropped
  PclSegmentationParams pcl;

  // Keys: method (oracle|pcl), oracle_min_points, pcl.<PclSegmentationParams fields>.
  static SegmentationParams from_config(const Config& section);
};

// Runs the chosen method (segment_oracle or segment_pcl; see their contracts).
std::vector<Segment> segment(const ObservedCloud& cloud, const SegmentationParams& params);

}  // namespace nerp::graph
