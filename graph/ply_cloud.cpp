#include "graph/cloud_file.h"

#include <pcl/io/ply/ply_parser.h>

#include <array>
#include <filesystem>
#include <vector>

#include "core/error.h"

namespace nerp::graph {
namespace {

namespace ply = pcl::io::ply;

// Collects the vertex element's x, y, z (float32 or float64) and red, green, blue (uint8).
class VertexReader {
 public:
  explicit VertexReader(const std::string& path) : path_(path) {}

  ply::ply_parser::element_callbacks_type element(const std::string& name, std::size_t count) {
    if (name != "vertex") return {};
    vertices_ = count;
    xyz_.reserve(3 * count);
    return {[this] { now_ = {0, 0, 0, 128, 128, 128}; },
            [this] {
              for (int k = 0; k < 3; ++k) xyz_.push_back(static_cast<float>(now_[k]));
              for (int k = 3; k < 6; ++k) rgb_.push_back(static_cast<std::uint8_t>(now_[k]));
            }};
  }
  template <class T>
  std::function<void(T)> scalar(const std::string& element, const std::string& property) {
    if (element != "vertex") return {};
    static constexpr std::array<const char*, 6> kNames{"x", "y", "z", "red", "green", "blue"};
    for (std::size_t k = 0; k < kNames.size(); ++k) {
      if (property != kNames[k]) continue;
      if (k < 3) seen_xyz_ += 1;
      if (k >= 3) seen_rgb_ += 1;
      return [this, k](T v) { now_[k] = static_cast<double>(v); };
    }
    return {};
  }

  CloudFile take() {
    NERP_CHECK(vertices_ > 0, path_ + ": no vertex element (or no vertices) in the PLY file");
    NERP_CHECK(seen_xyz_ == 3, path_ + ": the vertices have no x, y, z (float or double)");
    const auto n = static_cast<Index>(xyz_.size() / 3);
    NERP_CHECK(n == static_cast<Index>(vertices_),
               path_ + ": " + std::to_string(n) + " of " + std::to_string(vertices_) +
                   " vertices read (the file ends early or does not parse)");
    CloudFile c;
    c.points = Eigen::Map<const MatT<float>>(xyz_.data(), n, 3);
    c.rgb = Eigen::Map<const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        rgb_.data(), n, 3);
    c.has_colour = seen_rgb_ == 3;
    return c;
  }
  std::string errors;

 private:
  std::string path_;
  std::size_t vertices_ = 0;
  int seen_xyz_ = 0, seen_rgb_ = 0;
  std::array<double, 6> now_{};
  std::vector<float> xyz_;
  std::vector<std::uint8_t> rgb_;
};

}  // namespace

CloudFile read_ply_cloud(const std::string& path) {
  NERP_CHECK(std::filesystem::is_regular_file(path), path + ": no such file");
  VertexReader r(path);
  ply::ply_parser parser;
  parser.error_callback([&](std::size_t line, const std::string& message) {
    if (r.errors.empty()) r.errors = "line " + std::to_string(line) + ": " + message;
  });
  parser.warning_callback([](std::size_t, const std::string&) {});
  parser.info_callback([](std::size_t, const std::string&) {});
  parser.element_definition_callback(
      [&](const std::string& name, std::size_t count) { return r.element(name, count); });
  ply::ply_parser::scalar_property_definition_callbacks_type scalars;
  ply::ply_parser::at<ply::float32>(scalars) = [&](const std::string& e, const std::string& p) {
    return r.scalar<ply::float32>(e, p);
  };
  ply::ply_parser::at<ply::float64>(scalars) = [&](const std::string& e, const std::string& p) {
    return r.scalar<ply::float64>(e, p);
  };
  ply::ply_parser::at<ply::uint8>(scalars) = [&](const std::string& e, const std::string& p) {
    return r.scalar<ply::uint8>(e, p);
  };
  parser.scalar_property_definition_callbacks(scalars);
  const bool ok = parser.parse(path);
  NERP_CHECK(ok && r.errors.empty(),
             path + ": not a readable PLY file" + (r.errors.empty() ? "" : " (" + r.errors + ")"));
  return r.take();
}

}  // namespace nerp::graph
