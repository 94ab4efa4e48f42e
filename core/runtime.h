#pragma once
// Process-wide runtime settings for compute-heavy commands (train, bench, eval).
#include <cstdint>

namespace nerp {

// Sets the number of threads Eigen's GEMM uses (0 = all cores) and keeps freed tensor buffers
// in the heap: by default glibc returns large blocks to the OS and every forward pass would
// page-fault its activations back in (docs/design.md §13).
void configure_runtime(int threads);
int runtime_threads();

// Peak resident memory of this process so far, in bytes (VmHWM).
std::int64_t peak_rss_bytes();

}  // namespace nerp
