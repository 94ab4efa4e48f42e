#include "core/gemm_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <regex>

#include "core/error.h"
#include "core/rng.h"
#include "core/stats.h"

namespace nerp {
namespace {

using Clock = std::chrono::steady_clock;

const char* backend_name(GemmBackend b) {
  switch (b) {
    case GemmBackend::kEigen:
      return "Eigen";
    case GemmBackend::kOpenBlas:
      return "OpenBLAS";
    case GemmBackend::kAuto:
      break;
  }
  return "auto";
}

// Restores the process-wide backend setting on scope exit (a benchmark forces each in turn).
struct BackendScope {
  GemmBackend saved = gemm_backend_setting();
  ~BackendScope() { set_gemm_backend(saved); }
};

}  // namespace

double measure_gemm_gflops(Index m, Index k, Index n, int reps, GemmBackend backend, Op op_b) {
  NERP_CHECK(m >= 1 && k >= 1 && n >= 1 && reps >= 1,
             "gemm benchmark: sizes and repetitions must be >= 1");
  Rng rng(7);
  Mat a(m, k), b = op_b == Op::kNone ? Mat(k, n) : Mat(n, k), c(m, n);
  for (Index i = 0; i < a.size(); ++i) a.data()[i] = rng.uniformf() - 0.5f;
  for (Index i = 0; i < b.size(); ++i) b.data()[i] = rng.uniformf() - 0.5f;
  BackendScope scope;
  set_gemm_backend(backend);
  gemm<float>(a, Op::kNone, b, op_b, c);  // warm-up: pages, caches, the BLAS's buffers
  std::vector<double> rates;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    gemm<float>(a, Op::kNone, b, op_b, c);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    rates.push_back(2.0 * double(m) * double(k) * double(n) / std::max(s, 1e-12) / 1e9);
  }
  return median(rates);
}

GemmPeak measure_gemm_peak(int reps) {
  const double eigen = measure_gemm_gflops(1600, 512, 512, reps, GemmBackend::kEigen);
  const double blas = measure_gemm_gflops(1600, 512, 512, reps, GemmBackend::kOpenBlas);
  if (eigen >= blas) return {eigen, "Eigen"};
  return {blas, blas_description()};
}

std::string GemmPeak::describe() const {
  char text[200];
  std::snprintf(text, sizeof text, "%.1f GFLOP/s (%s, float 1600x512x512, same threads, median)",
                gflops, kernel.c_str());
  return text;
}

GemmShape parse_gemm_shape(const std::string& text) {
  static const std::regex re(R"((\d{1,5})x(\d{1,5})x(\d{1,5})(t?))");
  std::smatch m;
  NERP_CHECK(std::regex_match(text, m, re),
             "--sizes: '" + text + "' is not MxKxN (e.g. 1600x512x512; a trailing t transposes B)");
  GemmShape s{std::stoll(m[1]), std::stoll(m[2]), std::stoll(m[3]),
              m[4].length() ? Op::kTranspose : Op::kNone};
  NERP_CHECK(s.m >= 1 && s.k >= 1 && s.n >= 1, "--sizes: '" + text + "' has a zero size");
  return s;
}

std::vector<GemmShape> default_gemm_shapes() {
  // Training step (batch 64, 5 objects): 320 nodes, 640 pairs/triples, hidden 512, Linear = B^T.
  // Planner (one graph, 16 rollouts): 5..80 rows. Collision net: 128-point set abstraction.
  return {{1600, 512, 512, Op::kNone},     {640, 512, 512, Op::kTranspose},
          {320, 512, 512, Op::kTranspose}, {512, 640, 512, Op::kNone},
          {80, 512, 512, Op::kTranspose},  {16, 512, 512, Op::kTranspose},
          {5, 512, 512, Op::kTranspose},   {2048, 64, 128, Op::kTranspose},
          {256, 3, 64, Op::kTranspose}};
}

std::vector<GemmBenchRow> bench_gemm(const std::vector<GemmShape>& shapes, int reps_hint) {
  std::vector<GemmBenchRow> rows;
  for (const GemmShape& s : shapes) {
    // About reps_hint x 0.1 GFLOP of work per kernel, at least 5 runs.
    const double flop = 2.0 * double(s.m) * double(s.k) * double(s.n);
    const int reps = static_cast<int>(std::clamp(reps_hint * 1e8 / flop, 5.0, 5000.0));
    GemmBenchRow r{s.m, s.k, s.n, s.op_b};
    r.eigen = measure_gemm_gflops(s.m, s.k, s.n, reps, GemmBackend::kEigen, s.op_b);
    r.openblas = measure_gemm_gflops(s.m, s.k, s.n, reps, GemmBackend::kOpenBlas, s.op_b);
    r.nerp = measure_gemm_gflops(s.m, s.k, s.n, reps, GemmBackend::kAuto, s.op_b);
    r.chosen = gemm_backend_for(s.m, s.k, s.n);
    rows.push_back(r);
  }
  return rows;
}

std::string format_gemm_report(const std::vector<GemmBenchRow>& rows, int threads) {
  std::string out;
  char line[256];
  out += "nerp bench gemm: float C = A op(B), " + std::to_string(threads) +
         " thread(s), GFLOP/s (medians)\n  BLAS: " + blas_description() +
         "\n  nerp's path: " + gemm_rule() + "\n";
  out += "  shape            Eigen  OpenBLAS      nerp  path      nerp/best\n";
  for (const GemmBenchRow& r : rows) {
    const std::string shape = std::to_string(r.m) + "x" + std::to_string(r.k) + "x" +
                              std::to_string(r.n) + (r.op_b == Op::kTranspose ? "t" : "");
    std::snprintf(line, sizeof line, "  %-14s %7.1f  %8.1f  %8.1f  %-8s  %9.2f\n", shape.c_str(),
                  r.eigen, r.openblas, r.nerp, backend_name(r.chosen),
                  r.nerp / std::max(r.eigen, r.openblas));
    out += line;
  }
  return out;
}

}  // namespace nerp
