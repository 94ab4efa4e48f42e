#pragma once
// Point clouds as PLY files (ASCII, readable by MeshLab, CloudCompare, Open3D and PCL), written
// here so that sim/ needs no PCL io.
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace nerp::sim {

// Writes vertices with x y z (float), red green blue (uchar) and, when `ids` is not empty, an
// int property "instance".
//   requires: xyz (P, 3) and rgb (P, 3); ids empty or P long.
//   throws:   nerp::Error naming the path when it cannot be written.
void write_ply(const std::string& path,
               const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>& xyz,
               const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>& rgb,
               const std::vector<std::int32_t>& ids = {});

}  // namespace nerp::sim
