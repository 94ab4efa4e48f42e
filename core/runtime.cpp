#include "core/runtime.h"

#include <malloc.h>

#include <Eigen/Core>
#include <fstream>
#include <string>
#include <thread>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/log.h"

namespace nerp {

void warn_if_oversubscribed(int count, const char* what) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (cores > 0 && count > cores)
    logging::warn(what, " = ", count, " threads on a machine with ", cores,
                  " cores: they share the cores and run slower than ", cores,
                  " would (the default uses one per core)");
}

void configure_runtime(int threads) {
  warn_if_oversubscribed(threads, "threads");
  if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());
  if (threads <= 0) threads = 1;
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  Eigen::setNbThreads(threads);  // OpenBLAS follows it (core/gemm.cpp match_blas_threads)
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

int runtime_threads() {
  return Eigen::nbThreads();
}

std::int64_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
  return -1;
}

}  // namespace nerp
