#pragma once
// The one matrix product of nerp: C = alpha op(A) op(B) + beta C on row-major matrices, routed
// to the faster of two kernels for its size (docs/design.md §14).
//
// Backends:
//   kOpenBlas  Debian's OpenBLAS (cblas_sgemm/dgemm; runtime CPU dispatch; the OpenMP build
//              when nerp uses OpenMP, so `threads` and --jobs govern it like Eigen's GEMM).
//   kEigen     Eigen's own kernel, compiled for the build's -march.
// kAuto (the default) decides by the kernels each has on this machine, once per process:
//   - OpenBLAS runs AVX-512 kernels (SkylakeX, Cooperlake, SapphireRapids): large products go
//     to OpenBLAS, small ones (few rows or few multiply-adds, below) to Eigen (per-call packing,
//     not arithmetic, decides there);
//   - else, if Eigen was compiled with AVX-512: every product goes to Eigen (an AVX2 OpenBLAS
//     kernel is slower than Eigen's AVX-512 one);
//   - else (both AVX2 or less): as in the first case.
// OpenBLAS picks its kernels from the CPU, or from OPENBLAS_CORETYPE when that is set (the
// development machines set OPENBLAS_CORETYPE=Haswell, which limits it to AVX2 kernels; nerp
// leaves the user's setting alone). The choice depends only on the shapes, the build and that
// setting, so the same build on the same machine gives the same bytes.
#include <string>

#include "core/tensor.h"

namespace nerp {

enum class Op { kNone, kTranspose };
enum class GemmBackend { kAuto, kEigen, kOpenBlas };

template <typename T>
using ConstMatRef = Eigen::Ref<const MatT<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MatRef = Eigen::Ref<MatT<T>, 0, Eigen::OuterStride<>>;

// C (m, n) = alpha op(a) (m, k) op(b) (k, n) + beta C.
//   requires: the shapes agree (nerp::ShapeError otherwise); c shares no memory with a or b.
//   ensures:  with beta == 0, C's old contents are not read (NaN in C does not propagate).
template <typename T>
void gemm(const ConstMatRef<T>& a, Op op_a, const ConstMatRef<T>& b, Op op_b, MatRef<T> c,
          T alpha = T(1), T beta = T(0));

// The backend a product of these sizes goes to under the current setting (never kAuto).
GemmBackend gemm_backend_for(Index m, Index k, Index n);
// Process-wide override for benchmarks and tests (kAuto restores the size rule).
void set_gemm_backend(GemmBackend backend);
GemmBackend gemm_backend_setting();
// kAuto's rule on this machine in words, e.g. "Eigen for every product (Eigen's kernel has
// AVX-512, OpenBLAS's Haswell kernel has not)"; `nerp bench gemm` prints it.
std::string gemm_rule();

// "OpenBLAS 0.3.21 Cooperlake" (the library's version and the kernels in use), with
// "(OPENBLAS_CORETYPE=...)" when the environment chose them.
std::string blas_description();

}  // namespace nerp
