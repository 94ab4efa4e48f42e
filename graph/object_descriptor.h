#pragma once
// Appearance + shape descriptor of one segmented object, and the distance between two of them
// (the alignment cost, paper IV-A).
//
// The paper embeds each object's RGB crop with a pre-trained ResNet and compares embeddings by
// L2 distance. nerp has no pre-trained image network, and its objects are uniformly coloured
// primitives seen under Lambert shading, so a hand-made descriptor does the same job:
//  - hue-saturation histogram (OpenCV, HSV): hue and saturation do not change under shading,
//    so the same object matches itself on lit and shaded faces and from other viewpoints;
//  - value histogram: brightness separates e.g. dark from light objects of one hue, but
//    shading moves it, so it gets a small weight;
//  - shape: height above the table (always seen from an elevated camera, so robust to the
//    viewpoint) and the two horizontal PCA extents (partial views shrink them, so together
//    they weigh as much as the height).
#include "core/tensor.h"
#include "graph/segment.h"

namespace nerp::graph {

struct ObjectDescriptorParams {
  int hue_bins = 18;  // 20 degrees each
  int sat_bins = 4;
  int value_bins = 8;
  // Weights of the three parts of descriptor_distance (normalised by their sum).
  double weight_hue_sat = 1.0;
  double weight_value = 0.25;
  double weight_shape = 1.0;

  static constexpr int kMaxBins = 360;  // per histogram axis

  // throws nerp::Error naming the field: bins in [1, kMaxBins], weights finite >= 0, sum > 0.
  void validate() const;
};

struct ObjectDescriptor {
  RowVec hue_sat;  // (hue_bins * sat_bins) hue-major H-S histogram, sums to 1
  RowVec value;    // (value_bins) V histogram, sums to 1
  Vec3 shape;      // (height, major extent, minor extent), metres
};

// requires: segment.size() > 0 (throws nerp::Error otherwise); params valid.
//   points: (n, 3) table frame (z = height above the table); rgb: (n, 3) in [0, 1].
ObjectDescriptor describe_object(const Segment& segment, const ObjectDescriptorParams& params = {});

// Weighted mean of the Hellinger distances of the two histograms and a relative shape
// difference (height 1/2, each extent 1/4, each |a - b| / max(a, b, 1 cm) capped at 1).
//   requires: a and b made with the same bin counts (throws nerp::Error otherwise).
//   ensures:  result in [0, 1]; ~0 (< 1e-6) for identical descriptors; symmetric.
double descriptor_distance(const ObjectDescriptor& a, const ObjectDescriptor& b,
                           const ObjectDescriptorParams& params = {});

}  // namespace nerp::graph
