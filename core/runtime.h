#pragma once
// Process-wide runtime settings for compute-heavy commands (train, bench, eval).
#include <cstdint>

namespace nerp {

// Sets the number of threads Eigen's and OpenBLAS's GEMMs use (0 = all cores) and keeps freed
// tensor buffers in the heap: by default glibc returns large blocks to the OS and every forward
// pass would page-fault its activations back in (docs/design.md §13).
void configure_runtime(int threads);
// Warns (core/log.h) when `count` threads of `what` ("--jobs", "train.threads") exceed the
// machine's cores: allowed (a shared machine may want it) but slower, never silent.
void warn_if_oversubscribed(int count, const char* what);
int runtime_threads();

// Peak resident memory of this process so far, in bytes (VmHWM).
std::int64_t peak_rss_bytes();

}  // namespace nerp
