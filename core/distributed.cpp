#include "core/distributed.h"

#include <cstdio>
#include <cstdlib>

#include "core/error.h"

#ifdef NERP_WITH_MPI
#include <mpi.h>
#endif

namespace nerp::dist {
namespace {

int g_rank = 0, g_size = 1;
bool g_mpi = false;  // MPI_Init was called

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

bool built_with_mpi() {
#ifdef NERP_WITH_MPI
  return true;
#else
  return false;
#endif
}

void init(int* argc, char*** argv) {
#ifdef NERP_WITH_MPI
  if (g_mpi || !launched_by_mpi()) return;
  int provided = 0;
  // Worker threads (--jobs) compute; only the main thread calls MPI.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
#endif
}

void finalize() {
#ifdef NERP_WITH_MPI
  if (g_mpi) MPI_Finalize();
  g_mpi = false;
#endif
}

int rank() {
  return g_rank;
}
int size() {
  return g_size;
}
bool is_root() {
  return g_rank == 0;
}

void barrier() {
#ifdef NERP_WITH_MPI
  if (g_mpi) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

std::string broadcast(const std::string& value) {
#ifdef NERP_WITH_MPI
  if (!g_mpi || g_size == 1) return value;
  unsigned long long n = value.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  std::string out = g_rank == 0 ? value : std::string(n, '\0');
  if (n > 0) MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
#else
  return value;
#endif
}

std::vector<std::string> gather(const std::string& value) {
#ifdef NERP_WITH_MPI
  if (g_mpi && g_size > 1) {
    const int n = static_cast<int>(value.size());
    std::vector<int> sizes(static_cast<std::size_t>(g_size)), offsets(sizes.size());
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (g_rank == 0) {
      int total = 0;
      for (std::size_t r = 0; r < sizes.size(); ++r) offsets[r] = total, total += sizes[r];
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(value.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    std::vector<std::string> out;
    if (g_rank == 0)
      for (std::size_t r = 0; r < sizes.size(); ++r)
        out.push_back(
            all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(sizes[r])));
    return out;
  }
#endif
  return {value};
}

void check_same(const std::string& what, const std::string& value) {
  const std::vector<std::string> all = gather(value);
  std::string verdict;  // rank 0's finding, "" when every rank agrees
  for (std::size_t r = 1; r < all.size(); ++r)
    if (all[r] != all[0]) {
      verdict = what + " differs between rank 0 and rank " + std::to_string(r) +
                " (every rank must be started with the same command and files)";
      break;
    }
  verdict = broadcast(verdict);
  NERP_CHECK(verdict.empty(), verdict);
}

void abort(const std::string& message, int code) {
  if (g_size > 1)
    std::fprintf(stderr, "nerp (rank %d of %d): error: %s\n", g_rank, g_size, message.c_str());
  else
    std::fprintf(stderr, "nerp: error: %s\n", message.c_str());
  std::fflush(stderr);
#ifdef NERP_WITH_MPI
  if (g_mpi) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace nerp::dist
