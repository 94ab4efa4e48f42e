#include "core/gemm.h"

#include <cblas.h>
#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.h"

namespace nerp {
namespace {

// Where Eigen's kernel is at least as fast as OpenBLAS's AVX-512 one (`nerp bench gemm`, README
// "Performance"): fewer than 20 rows of C (OpenBLAS packs both operands for any size, and its
// kernel tiles are taller) or fewer than 2^17 multiply-adds.
constexpr Index kEigenRowsBelow = 20;
constexpr Index kEigenBelow = Index(1) << 17;

std::atomic<GemmBackend> g_backend{GemmBackend::kAuto};

CBLAS_TRANSPOSE cblas_op(Op op) {
  return op == Op::kNone ? CblasNoTrans : CblasTrans;
}

template <typename T>
void eigen_gemm(const ConstMatRef<T>& a, Op op_a, const ConstMatRef<T>& b, Op op_b, MatRef<T> c,
                T alpha, T beta) {
  // beta == 0 assigns (C is not read, and no pass zeroes it first); else C = beta C, then +=.
  const bool assign = beta == T(0);
  if (!assign && beta != T(1)) c *= beta;
  // Four cases so that Eigen sees plain (transposed) blocks and picks its GEMM kernel.
  const auto run = [&](const auto& lhs, const auto& rhs) {
    if (assign)
      c.noalias() = alpha * lhs * rhs;
    else
      c.noalias() += alpha * lhs * rhs;
  };
  if (op_a == Op::kNone && op_b == Op::kNone)
    run(a, b);
  else if (op_a == Op::kNone)
    run(a, b.transpose());
  else if (op_b == Op::kNone)
    run(a.transpose(), b);
  else
    run(a.transpose(), b.transpose());
}

// Row-major leading dimension: BLAS wants >= max(1, stored cols) even for empty matrices.
template <typename Ref>
int leading(const Ref& m) {
  return static_cast<int>(std::max<Index>({1, m.outerStride(), m.cols()}));
}

// OpenBLAS's OpenMP build sizes its team by the calling thread's omp_get_max_threads(), a
// per-thread setting that a new std::thread (an evaluation worker, a datagen job) starts at the
// number of cores; Eigen's thread count is process-wide. nerp's one thread setting is Eigen's
// (configure_runtime), so the calling thread is brought to it first: without this, workers ran
// two-thread OpenBLAS GEMMs beside each other on two cores (README "Performance").
void match_blas_threads() {
#ifdef _OPENMP
  const int want = Eigen::nbThreads();
  if (omp_get_max_threads() != want) omp_set_num_threads(want);
#endif
}

void blas_gemm(Op op_a, Op op_b, int m, int n, int k, float alpha, const ConstMatRef<float>& a,
               const ConstMatRef<float>& b, float beta, MatRef<float>& c) {
  cblas_sgemm(CblasRowMajor, cblas_op(op_a), cblas_op(op_b), m, n, k, alpha, a.data(), leading(a),
              b.data(), leading(b), beta, c.data(), leading(c));
}
void blas_gemm(Op op_a, Op op_b, int m, int n, int k, double alpha, const ConstMatRef<double>& a,
               const ConstMatRef<double>& b, double beta, MatRef<double>& c) {
  cblas_dgemm(CblasRowMajor, cblas_op(op_a), cblas_op(op_b), m, n, k, alpha, a.data(), leading(a),
              b.data(), leading(b), beta, c.data(), leading(c));
}

// OpenBLAS's own queries, looked up so that another CBLAS (no such functions) still links.
template <typename F>
F blas_symbol(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}

std::string corename() {
  auto get = blas_symbol<char* (*)()>("openblas_get_corename");
  return get ? std::string(get()) : std::string();
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

bool blas_has_avx512() {
  const std::string core = lower(corename());
  return core == "skylakex" || core == "cooperlake" || core == "sapphirerapids";
}

#ifdef EIGEN_VECTORIZE_AVX512
constexpr bool kEigenAvx512 = true;
#else
constexpr bool kEigenAvx512 = false;
#endif

// The size rule of kAuto for this process (core/gemm.h): read once, so it cannot change
// between two products.
bool large_to_blas() {
  static const bool to_blas = blas_has_avx512() || !kEigenAvx512;
  return to_blas;
}

}  // namespace

template <typename T>
void gemm(const ConstMatRef<T>& a, Op op_a, const ConstMatRef<T>& b, Op op_b, MatRef<T> c, T alpha,
          T beta) {
  const Index m = op_a == Op::kNone ? a.rows() : a.cols();
  const Index k = op_a == Op::kNone ? a.cols() : a.rows();
  const Index kb = op_b == Op::kNone ? b.rows() : b.cols();
  const Index n = op_b == Op::kNone ? b.cols() : b.rows();
  NERP_CHECK_SHAPE(k == kb && c.rows() == m && c.cols() == n,
                   "gemm: op(A) " + shape_str(m, k) + " times op(B) " + shape_str(kb, n) +
                       " into C " + shape_str(c.rows(), c.cols()));
  if (m == 0 || n == 0) return;
  if (gemm_backend_for(m, k, n) == GemmBackend::kEigen || k == 0) {
    eigen_gemm<T>(a, op_a, b, op_b, c, alpha, beta);
    return;
  }
  match_blas_threads();
  blas_gemm(op_a, op_b, static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), alpha, a, b,
            beta, c);
}

GemmBackend gemm_backend_for(Index m, Index k, Index n) {
  const GemmBackend b = g_backend.load(std::memory_order_relaxed);
  if (b != GemmBackend::kAuto) return b;
  const bool large = m >= kEigenRowsBelow && m * k * n >= kEigenBelow;
  return large_to_blas() && large ? GemmBackend::kOpenBlas : GemmBackend::kEigen;
}

void set_gemm_backend(GemmBackend backend) {
  g_backend.store(backend, std::memory_order_relaxed);
}
GemmBackend gemm_backend_setting() {
  return g_backend.load(std::memory_order_relaxed);
}
std::string gemm_rule() {
  if (!large_to_blas())
    return "Eigen for every product (Eigen's kernel has AVX-512, OpenBLAS's " + corename() +
           " kernel has not)";
  return "OpenBLAS for C with >= " + std::to_string(kEigenRowsBelow) +
         " rows and m*k*n >= " + std::to_string(kEigenBelow) + ", Eigen for the rest";
}

std::string blas_description() {
  auto config = blas_symbol<char* (*)()>("openblas_get_config");
  std::string s = config ? std::string(config()) : std::string("a CBLAS");
  // "OpenBLAS 0.3.21 DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64": keep the version.
  const auto cut = s.find(" DYNAMIC_ARCH");
  if (cut != std::string::npos) s = s.substr(0, cut);
  const std::string core = corename();
  if (!core.empty()) s += " " + core;
  if (const char* forced = std::getenv("OPENBLAS_CORETYPE"))
    s += std::string(" (OPENBLAS_CORETYPE=") + forced + " in the environment)";
  return s;
}

template void gemm<float>(const ConstMatRef<float>&, Op, const ConstMatRef<float>&, Op,
                          MatRef<float>, float, float);
template void gemm<double>(const ConstMatRef<double>&, Op, const ConstMatRef<double>&, Op,
                           MatRef<double>, double, double);

}  // namespace nerp
