#include "graph/object_descriptor.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace nerp::graph {
namespace {

// Quantiles rather than min/max: one stray point (noise, a mis-assigned edge point) must not
// change the descriptor.
constexpr double kLowQuantile = 0.02, kHighQuantile = 0.98;

float quantile(std::vector<float> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Normalised histogram of `hsv` channels as a flat row, first channel major.
//   hsv: (1, n) CV_32FC3, H in [0, 360), S and V in [0, 1]
RowVec histogram(const cv::Mat& hsv, std::vector<int> channels, std::vector<int> bins,
                 std::vector<float> ranges) {
  cv::Mat hist;
  cv::calcHist(std::vector<cv::Mat>{hsv}, channels, cv::Mat(), hist, bins, ranges);
  hist.convertTo(hist, CV_32F);
  RowVec out(static_cast<Index>(hist.total()));
  std::copy(hist.ptr<float>(), hist.ptr<float>() + hist.total(), out.data());
  const float sum = out.sum();
  if (sum > 0) out /= sum;
  return out;
}

// Spreads each hue bin a quarter into each circular neighbour, so a hue near a bin edge (uint8
// rounding moves it) does not flip the whole object into the next bin.
//   h: (hue_bins * sat_bins) hue-major
RowVec smooth_hue(const RowVec& h, int hue_bins, int sat_bins) {
  if (hue_bins < 3) return h;
  RowVec out = RowVec::Zero(h.size());
  for (int i = 0; i < hue_bins; ++i) {
    const int prev = (i + hue_bins - 1) % hue_bins, next = (i + 1) % hue_bins;
    for (int s = 0; s < sat_bins; ++s) {
      out(i * sat_bins + s) = 0.5f * h(i * sat_bins + s) + 0.25f * h(prev * sat_bins + s) +
                              0.25f * h(next * sat_bins + s);
    }
  }
  return out;
}

// sqrt(1 - Bhattacharyya coefficient), in [0, 1]. In double and divided by the actual sums, so
// that float rounding of the normalisation does not make a histogram differ from itself.
double hellinger(const RowVec& p, const RowVec& q) {
  const Eigen::RowVectorXd pd = p.cast<double>(), qd = q.cast<double>();
  const double mass = std::sqrt(pd.sum() * qd.sum());
  if (!(mass > 0)) return pd.sum() == qd.sum() ? 0.0 : 1.0;  // an empty histogram
  const double bc = pd.cwiseProduct(qd).cwiseSqrt().sum() / mass;
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double relative_difference(float a, float b) {
  constexpr float kFloor = 0.01f;  // metres: below a centimetre, differences are noise
  return std::min(1.0f, std::abs(a - b) / std::max({a, b, kFloor}));
}

}  // namespace

void ObjectDescriptorParams::validate() const {
  auto bins = [](const char* name, int v) {
    NERP_CHECK(v >= 1 && v <= kMaxBins,
               std::string("ObjectDescriptorParams.") + name + ": expected a bin count in [1, " +
                   std::to_string(kMaxBins) + "], got " + std::to_string(v));
  };
  bins("hue_bins", hue_bins);
  bins("sat_bins", sat_bins);
  bins("value_bins", value_bins);
  auto weight = [](const char* name, double v) {
    NERP_CHECK(std::isfinite(v) && v >= 0, std::string("ObjectDescriptorParams.") + name +
                                               ": expected a finite weight >= 0, got " +
                                               std::to_string(v));
  };
  weight("weight_hue_sat", weight_hue_sat);
  weight("weight_value", weight_value);
  weight("weight_shape", weight_shape);
  NERP_CHECK(weight_hue_sat + weight_value + weight_shape > 0,
             "ObjectDescriptorParams: expected at least one positive weight");
}

ObjectDescriptor describe_object(const Segment& segment, const ObjectDescriptorParams& params) {
  params.validate();
  const Index n = segment.size();
  NERP_CHECK(n > 0, "describe_object: segment: expected at least one point");
  NERP_CHECK_SHAPE(segment.points.cols() == 3 && segment.rgb.rows() == n && segment.rgb.cols() == 3,
                   "describe_object: segment: expected points and rgb (n, 3), got " +
                       shape_str(segment.points) + " and " + shape_str(segment.rgb));

  // The object's colours as a 1 x n image, so OpenCV's colour conversion and histograms apply.
  cv::Mat rgb(1, static_cast<int>(n), CV_32FC3);
  for (Index i = 0; i < n; ++i) {
    rgb.at<cv::Vec3f>(0, static_cast<int>(i)) =
        cv::Vec3f(segment.rgb(i, 0), segment.rgb(i, 1), segment.rgb(i, 2));
  }
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);  // float: H in [0, 360), S, V in [0, 1]
  // Upper bounds are exclusive in calcHist; S = 1 and V = 1 occur (pure colours, white).
  constexpr float kTop = 1.0001f;
  ObjectDescriptor d;
  d.hue_sat = smooth_hue(
      histogram(hsv, {0, 1}, {params.hue_bins, params.sat_bins}, {0.f, 360.f, 0.f, kTop}),
      params.hue_bins, params.sat_bins);
  d.value = histogram(hsv, {2}, {params.value_bins}, {0.f, kTop});

  // Shape: height above the table and the horizontal extents along the principal axes.
  std::vector<float> z(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) z[i] = segment.points(i, 2);
  const float height = quantile(z, kHighQuantile);
  // Principal axes of the 2x2 xy covariance in closed form (angle of the major axis); this
  // also avoids GCC 12's false -Warray-bounds inside Eigen's 2x2 eigensolver under AVX-512.
  const Eigen::MatrixX2f xy = segment.points.leftCols<2>();
  const Eigen::RowVector2f mean = xy.colwise().mean();
  const Eigen::MatrixX2f centred = xy.rowwise() - mean;
  const Eigen::Matrix2f cov = centred.transpose() * centred / static_cast<float>(n);
  const float angle = 0.5f * std::atan2(2 * cov(0, 1), cov(0, 0) - cov(1, 1));
  const Eigen::Vector2f axes[2] = {{std::cos(angle), std::sin(angle)},
                                   {-std::sin(angle), std::cos(angle)}};
  float extents[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXf proj = centred * axes[k];
    std::vector<float> v(proj.data(), proj.data() + proj.size());
    extents[k] = quantile(v, kHighQuantile) - quantile(v, kLowQuantile);
  }
  d.shape = Vec3(height, std::max(extents[0], extents[1]), std::min(extents[0], extents[1]));
  return d;
}

double descriptor_distance(const ObjectDescriptor& a, const ObjectDescriptor& b,
                           const ObjectDescriptorParams& params) {
  params.validate();
  NERP_CHECK_SHAPE(a.hue_sat.size() == b.hue_sat.size() && a.value.size() == b.value.size(),
                   "descriptor_distance: expected descriptors with the same bins, got " +
                       std::to_string(a.hue_sat.size()) + "+" + std::to_string(a.value.size()) +
                       " and " + std::to_string(b.hue_sat.size()) + "+" +
                       std::to_string(b.value.size()));
  const double shape = 0.5 * relative_difference(a.shape(0), b.shape(0)) +
                       0.25 * relative_difference(a.shape(1), b.shape(1)) +
                       0.25 * relative_difference(a.shape(2), b.shape(2));
  const double w = params.weight_hue_sat + params.weight_value + params.weight_shape;
  return (params.weight_hue_sat * hellinger(a.hue_sat, b.hue_sat) +
          params.weight_value * hellinger(a.value, b.value) + params.weight_shape * shape) /
         w;
}

}  // namespace nerp::graph
