#include "sim/ply_writer.h"

#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp::sim {

void write_ply(const std::string& path,
               const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>& xyz,
               const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>& rgb,
               const std::vector<std::int32_t>& ids) {
  const Eigen::Index n = xyz.rows();
  NERP_CHECK(rgb.rows() == n && (ids.empty() || static_cast<Eigen::Index>(ids.size()) == n),
             path + ": write_ply: xyz, rgb and ids must have one row per point");
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment nerp object clouds, table frame, metres\n"
    << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!ids.empty()) s << "property int instance\n";
  s << "end_header\n";
  s.precision(7);
  for (Eigen::Index i = 0; i < n; ++i) {
    s << xyz(i, 0) << ' ' << xyz(i, 1) << ' ' << xyz(i, 2) << ' ' << int{rgb(i, 0)} << ' '
      << int{rgb(i, 1)} << ' ' << int{rgb(i, 2)};
    if (!ids.empty()) s << ' ' << ids[static_cast<std::size_t>(i)];
    s << '\n';
  }
  atomic_write(path, s.str());
}

}  // namespace nerp::sim
