#include "graph/alignment.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "graph/hungarian.h"

namespace nerp::graph {

AlignmentParams AlignmentParams::from_config(const Config& f, const AlignmentParams& defaults) {
  AlignmentParams a = defaults;
  ObjectDescriptorParams& d = a.descriptor;
  constexpr int kBins = ObjectDescriptorParams::kMaxBins;
  a.max_cost = f.get_double("max_cost", a.max_cost, kMinMaxCost, 1.0);
  d.hue_bins = f.get_int("hue_bins", d.hue_bins, 1, kBins);
  d.sat_bins = f.get_int("sat_bins", d.sat_bins, 1, kBins);
  d.value_bins = f.get_int("value_bins", d.value_bins, 1, kBins);
  d.weight_hue_sat = f.get_double("weight_hue_sat", d.weight_hue_sat, 0.0);
  d.weight_value = f.get_double("weight_value", d.weight_value, 0.0);
  d.weight_shape = f.get_double("weight_shape", d.weight_shape, 0.0);
  try {
    a.validate();  // what the ranges cannot say: finite weights with a positive sum
  } catch (const Error& e) {
    throw Error(where(f.file(), f.path()) + ": " + e.what());
  }
  return a;
}

void AlignmentParams::validate() const {
  descriptor.validate();
  NERP_CHECK(
      std::isfinite(max_cost) && max_cost >= kMinMaxCost && max_cost <= 1,
      "AlignmentParams.max_cost: expected a value in [1e-09, 1], got " + std::to_string(max_cost));
}

MatD descriptor_cost_matrix(const std::vector<ObjectDescriptor>& current,
                            const std::vector<ObjectDescriptor>& target,
                            const ObjectDescriptorParams& params) {
  MatD cost(static_cast<Index>(current.size()), static_cast<Index>(target.size()));
  for (std::size_t i = 0; i < current.size(); ++i)
    for (std::size_t j = 0; j < target.size(); ++j)
      cost(static_cast<Index>(i), static_cast<Index>(j)) =
          descriptor_distance(current[i], target[j], params);
  return cost;
}

Alignment align(const std::vector<ObjectDescriptor>& current,
                const std::vector<ObjectDescriptor>& target, const AlignmentParams& params) {
  params.validate();
  Alignment out;
  out.cost = descriptor_cost_matrix(current, target, params.descriptor);
  MatD gated = out.cost;  // (N_t, N_T) with too-different pairs forbidden
  for (Index i = 0; i < gated.size(); ++i)
    if (gated.data()[i] > params.max_cost)
      gated.data()[i] = std::numeric_limits<double>::infinity();
  const Assignment as = hungarian(gated);
  for (std::size_t i = 0; i < as.row_to_col.size(); ++i) {
    if (as.row_to_col[i] >= 0) {
      out.matches.emplace_back(static_cast<int>(i), as.row_to_col[i]);
    } else {
      out.unmatched_current.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t j = 0; j < as.col_to_row.size(); ++j)
    if (as.col_to_row[j] < 0) out.unmatched_target.push_back(static_cast<int>(j));
  return out;
}

Alignment align_segments(const std::vector<Segment>& current, const std::vector<Segment>& target,
                         const AlignmentParams& params) {
  params.validate();
  auto describe_all = [&](const std::vector<Segment>& segments, const char* side) {
    std::vector<ObjectDescriptor> d;
    d.reserve(segments.size());
    for (std::size_t i = 0; i < segments.size(); ++i) {
      NERP_CHECK(segments[i].size() > 0, std::string("align_segments: ") + side + "[" +
                                             std::to_string(i) + "]: expected a non-empty segment");
      d.push_back(describe_object(segments[i], params.descriptor));
    }
    return d;
  };
  return align(describe_all(current, "current"), describe_all(target, "target"), params);
}

}  // namespace nerp::graph
