#pragma once
// Tensor aliases used everywhere in nerp. Row-major so that a row is one sample, one node or
// one point, and so that the memory layout matches PyTorch's (and safetensors') C order.
#include <Eigen/Core>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace nerp {

template <typename T>
using MatT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using RowVecT = Eigen::Matrix<T, 1, Eigen::Dynamic, Eigen::RowMajor>;

using Mat = MatT<float>;    // (rows, cols) float32: the default tensor
using MatD = MatT<double>;  // float64, for gradient checks
using RowVec = RowVecT<float>;
using Vec3 = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;

using Index = std::int64_t;
using IndexVec = std::vector<std::int32_t>;  // row indices into a tensor

// "(3, 4)" — used in every shape error message.
template <typename Derived>
std::string shape_str(const Eigen::EigenBase<Derived>& m) {
  std::ostringstream s;
  s << "(" << m.rows() << ", " << m.cols() << ")";
  return s.str();
}
inline std::string shape_str(Index rows, Index cols) {
  std::ostringstream s;
  s << "(" << rows << ", " << cols << ")";
  return s.str();
}

}  // namespace nerp
