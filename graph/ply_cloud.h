#pragma once
// Point clouds from PLY files (docs/design.md §15): a camera's cloud given as `cloud.ply`
// instead of colour and depth images. Read with PCL's PLY parser (libpcl_io_ply: ASCII and
// binary, either byte order), behind std types like the rest of graph/'s PCL use.
#include <string>

#include "core/tensor.h"

namespace nerp::graph {

struct PlyCloud {
  MatT<float> points;  // (N, 3) the vertices' x, y, z (float or double in the file)
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> rgb;  // (N, 3); grey without
  bool has_colour = false;  // the vertices carry red, green, blue (uchar)
};

// throws: nerp::Error "<path>: ..." when the file is missing, does not parse as PLY, has no
//         vertex element or no x, y, z properties, or holds no vertex.
PlyCloud read_ply_cloud(const std::string& path);

}  // namespace nerp::graph
