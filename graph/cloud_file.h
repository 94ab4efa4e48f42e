#pragma once
// Point clouds from files (docs/design.md §15): a camera's cloud given as `cloud.ply` or
// `cloud.pcd` instead of colour and depth images, behind std types like the rest of graph/'s
// PCL use.
//  - PLY: PCL's PLY parser (libpcl_io_ply: ASCII and binary, either byte order).
//  - PCD (PCL's own format, what pcl_ros and PCL tools write): read here, because PCL's PCD
//    reader lives in pcl_io, which links about 30 VTK libraries into every binary. DATA ascii,
//    binary and binary_compressed (LZF, Debian's liblzf, the algorithm PCL uses), fields x, y, z
//    (F 4 or F 8) and optionally rgb or rgba (the packed 0x00RRGGBB of PCL's PointXYZRGB, F 4 or
//    U 4); other fields are skipped. Little-endian, as PCL writes it on x86.
#include <string>

#include "core/tensor.h"

namespace nerp::graph {

struct CloudFile {
  MatT<float> points;  // (N, 3) x, y, z (float or double in the file); NaN rows kept
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> rgb;  // (N, 3); grey without
  bool has_colour = false;  // PLY: red, green, blue (uchar); PCD: an rgb or rgba field
};

// throws: nerp::Error "<path>: ..." when the file is missing, does not parse as PLY, has no
//         vertex element or no x, y, z properties, or holds no vertex.
CloudFile read_ply_cloud(const std::string& path);

// throws: nerp::Error "<path>: ..." naming the header line or field when the file is missing,
//         a header line is missing or malformed (FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT,
//         POINTS, DATA), sizes disagree (WIDTH x HEIGHT != POINTS, field counts), x, y or z is
//         missing or not F 4 / F 8, the data ends early, or LZF decompression fails.
CloudFile read_pcd_cloud(const std::string& path);
// The same on a file's bytes; `path` names them in errors.
CloudFile parse_pcd_cloud(const std::string& bytes, const std::string& path);

}  // namespace nerp::graph
