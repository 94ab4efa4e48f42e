#include "core/gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.h"
#include "core/gemm_bench.h"
#include "core/rng.h"

namespace nerp {
namespace {

template <typename T>
MatT<T> random_mat(Index rows, Index cols, Rng& rng) {
  MatT<T> m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<T>(rng.uniform() - 0.5);
  return m;
}

// Restores kAuto whatever a test forced.
struct BackendGuard {
  ~BackendGuard() { set_gemm_backend(GemmBackend::kAuto); }
};

template <typename T>
void check_all_cases(GemmBackend backend, Index m, Index k, Index n, double tol) {
  BackendGuard guard;
  set_gemm_backend(backend);
  Rng rng(11);
  for (const Op op_a : {Op::kNone, Op::kTranspose})
    for (const Op op_b : {Op::kNone, Op::kTranspose}) {
      const MatT<T> a = op_a == Op::kNone ? random_mat<T>(m, k, rng) : random_mat<T>(k, m, rng);
      const MatT<T> b = op_b == Op::kNone ? random_mat<T>(k, n, rng) : random_mat<T>(n, k, rng);
      const MatT<T> c0 = random_mat<T>(m, n, rng);
      const MatT<T> oa = op_a == Op::kNone ? a : MatT<T>(a.transpose());
      const MatT<T> ob = op_b == Op::kNone ? b : MatT<T>(b.transpose());
      const T alpha = T(0.75), beta = T(-1.5);
      MatT<T> expected = alpha * (oa * ob) + beta * c0;
      MatT<T> c = c0;
      gemm<T>(a, op_a, b, op_b, c, alpha, beta);
      EXPECT_LE((c - expected).cwiseAbs().maxCoeff(), tol)
          << "backend " << int(backend) << " op_a " << int(op_a) << " op_b " << int(op_b);
    }
}

TEST(Gemm, EveryTransposeCaseMatchesEigenOnBothBackends) {
  for (const GemmBackend b : {GemmBackend::kEigen, GemmBackend::kOpenBlas, GemmBackend::kAuto}) {
    check_all_cases<float>(b, 37, 65, 29, 1e-5);
    check_all_cases<float>(b, 64, 512, 48, 1e-4);
    check_all_cases<double>(b, 37, 65, 29, 1e-12);
    check_all_cases<double>(b, 3, 1, 2, 1e-14);
  }
}

TEST(Gemm, BetaZeroDoesNotReadC) {
  for (const GemmBackend b : {GemmBackend::kEigen, GemmBackend::kOpenBlas}) {
    BackendGuard guard;
    set_gemm_backend(b);
    Rng rng(3);
    const Mat a = random_mat<float>(40, 30, rng), w = random_mat<float>(50, 30, rng);
    Mat c = Mat::Constant(40, 50, std::numeric_limits<float>::quiet_NaN());
    gemm<float>(a, Op::kNone, w, Op::kTranspose, c);
    EXPECT_TRUE(c.allFinite()) << "backend " << int(b);
    EXPECT_LE((c - a * w.transpose()).cwiseAbs().maxCoeff(), 1e-5);
  }
}

TEST(Gemm, BlocksWithAnOuterStrideAreReadAndWrittenInPlace) {
  // The k-GNN's pooled_linear multiplies by w.leftCols(in) and writes dw.leftCols(in).
  for (const GemmBackend b : {GemmBackend::kEigen, GemmBackend::kOpenBlas}) {
    BackendGuard guard;
    set_gemm_backend(b);
    Rng rng(5);
    const Mat h = random_mat<float>(30, 24, rng), w = random_mat<float>(40, 25, rng);
    Mat out = Mat::Constant(30, 41, 7.0f);
    gemm<float>(h, Op::kNone, w.leftCols(24), Op::kTranspose, out.leftCols(40));
    EXPECT_LE((out.leftCols(40) - h * w.leftCols(24).transpose()).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_TRUE((out.col(40).array() == 7.0f).all()) << "the column beside the block was written";
  }
}

TEST(Gemm, EmptyAndZeroDepthProducts) {
  for (const GemmBackend b : {GemmBackend::kEigen, GemmBackend::kOpenBlas}) {
    BackendGuard guard;
    set_gemm_backend(b);
    Mat a(4, 0), bm(0, 3), c = Mat::Constant(4, 3, 2.0f);
    gemm<float>(a, Op::kNone, bm, Op::kNone, c, 1.0f, 0.5f);  // k = 0: C = beta C
    EXPECT_TRUE((c.array() == 1.0f).all());
    Mat e(0, 3), f(3, 5), g(0, 5);
    gemm<float>(e, Op::kNone, f, Op::kNone, g);  // m = 0: nothing to do
    EXPECT_EQ(g.rows(), 0);
  }
}

TEST(Gemm, MismatchedShapesAreRefusedWithTheShapes) {
  Mat a(3, 4), b(5, 2), c(3, 2);
  try {
    gemm<float>(a, Op::kNone, b, Op::kNone, c);
    FAIL() << "expected a ShapeError";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("(3, 4)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(5, 2)"), std::string::npos) << e.what();
  }
  Mat c_bad(3, 3);
  Mat b_ok(4, 2);
  EXPECT_THROW(gemm<float>(a, Op::kNone, b_ok, Op::kNone, c_bad), ShapeError);
}

TEST(Gemm, AutoSendsSmallProductsToEigen) {
  set_gemm_backend(GemmBackend::kAuto);
  EXPECT_EQ(gemm_backend_for(5, 512, 512), GemmBackend::kEigen);  // few rows
  EXPECT_EQ(gemm_backend_for(32, 16, 16), GemmBackend::kEigen);   // few multiply-adds
  const GemmBackend large = gemm_backend_for(1600, 512, 512);
  EXPECT_NE(large, GemmBackend::kAuto);
  EXPECT_FALSE(gemm_rule().empty());
  BackendGuard guard;
  set_gemm_backend(GemmBackend::kOpenBlas);
  EXPECT_EQ(gemm_backend_for(5, 512, 512), GemmBackend::kOpenBlas);
}

#ifdef _OPENMP
TEST(Gemm, OpenBlasInANewThreadUsesNerpsThreadCount) {
  // A new thread's OpenMP count starts at the core count; nerp's setting is Eigen's.
  const int saved = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  int seen = -1;
  std::thread worker([&] {
    omp_set_num_threads(4);  // what a fresh thread may start with on a 4-core machine
    BackendGuard guard;
    set_gemm_backend(GemmBackend::kOpenBlas);
    Rng rng(2);
    const Mat a = random_mat<float>(64, 64, rng), b = random_mat<float>(64, 64, rng);
    Mat c(64, 64);
    gemm<float>(a, Op::kNone, b, Op::kNone, c);
    seen = omp_get_max_threads();
  });
  worker.join();
  Eigen::setNbThreads(saved);
  EXPECT_EQ(seen, 1);
}
#endif

TEST(GemmBench, ShapesAreParsedOrRefusedByName) {
  const GemmShape s = parse_gemm_shape("320x512x64t");
  EXPECT_EQ(s.m, 320);
  EXPECT_EQ(s.k, 512);
  EXPECT_EQ(s.n, 64);
  EXPECT_EQ(s.op_b, Op::kTranspose);
  EXPECT_EQ(parse_gemm_shape("2x3x4").op_b, Op::kNone);
  for (const char* bad : {"320x512", "0x5x5", "axbxc", "3x4x5tt", ""}) {
    try {
      parse_gemm_shape(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--sizes"), std::string::npos) << e.what();
    }
  }
}

TEST(GemmBench, RatesAreMeasuredForEveryRow) {
  const auto rows = bench_gemm({parse_gemm_shape("32x32x32"), parse_gemm_shape("24x48x40t")}, 1);
  ASSERT_EQ(rows.size(), 2u);
  for (const GemmBenchRow& r : rows) {
    EXPECT_GT(r.eigen, 0);
    EXPECT_GT(r.openblas, 0);
    EXPECT_GT(r.nerp, 0);
  }
  const std::string report = format_gemm_report(rows, 1);
  EXPECT_NE(report.find("24x48x40t"), std::string::npos) << report;
  EXPECT_NE(report.find("nerp's path"), std::string::npos) << report;
}

}  // namespace
}  // namespace nerp
