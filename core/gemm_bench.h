#pragma once
// `nerp bench gemm` and the GEMM peak every other benchmark compares with: the rate of nerp's
// product (core/gemm.h) beside Eigen's and OpenBLAS's kernels on the same operands, same run.
#include <string>
#include <vector>

#include "core/gemm.h"

namespace nerp {

// Median GFLOP/s of C (m, n) = A (m, k) op_b(B) through `backend`, over `reps` timed runs after
// one warm-up (operands drawn from a fixed seed).
double measure_gemm_gflops(Index m, Index k, Index n, int reps,
                           GemmBackend backend = GemmBackend::kAuto, Op op_b = Op::kNone);

// The machine's GEMM peak for a benchmark's "ratio of peak": the faster kernel on float
// 1600x512x512 at the current thread count.
struct GemmPeak {
  double gflops = 0;
  std::string kernel;  // "OpenBLAS 0.3.21 SkylakeX" or "Eigen"
  // "183.2 GFLOP/s (OpenBLAS 0.3.21 SkylakeX, float 1600x512x512, same threads, median)"
  std::string describe() const;
};
GemmPeak measure_gemm_peak(int reps = 15);

struct GemmBenchRow {
  Index m = 0, k = 0, n = 0;
  Op op_b = Op::kNone;
  double nerp = 0, eigen = 0, openblas = 0;  // GFLOP/s, medians
  GemmBackend chosen = GemmBackend::kEigen;  // where nerp's path sends this size
};
// "1600x512x512" or "320x512x512t" (t: B transposed, the Linear layer's case).
struct GemmShape {
  Index m, k, n;
  Op op_b;
};
GemmShape parse_gemm_shape(const std::string& text);  // throws nerp::Error naming the text
// The default list: the training step's, the planner's and the collision net's shapes.
std::vector<GemmShape> default_gemm_shapes();
std::vector<GemmBenchRow> bench_gemm(const std::vector<GemmShape>& shapes, int reps_hint);
std::string format_gemm_report(const std::vector<GemmBenchRow>& rows, int threads);

}  // namespace nerp
