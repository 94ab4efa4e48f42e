#include "core/distributed.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "core/error.h"

#ifdef NERP_WITH_MPI
#include <mpi.h>
#endif

namespace nerp::dist {
namespace {

int g_rank = 0, g_size = 1;
bool g_mpi = false;     // MPI_Init was called
bool g_agreed = false;  // check_same / check_all threw

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef NERP_WITH_MPI
// Completes `request`, testing it every 200 µs in between (a blocking MPI call polls a core at
// 100% for as long as it waits).
void wait(MPI_Request& request) {
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}
#endif

// Rank 0's verdict, broadcast: every rank throws the same error (an agreed one) or none.
void throw_if_any(const std::string& verdict) {
  g_agreed = !verdict.empty();
  NERP_CHECK(verdict.empty(), verdict);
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

bool error_agreed() {
  return g_agreed;
}

void barrier() {
#ifdef NERP_WITH_MPI
  if (!g_mpi || g_size == 1) return;
  MPI_Request r;
  MPI_Ibarrier(MPI_COMM_WORLD, &r);
  wait(r);
#endif
}

std::string broadcast(const std::string& value) {
#ifdef NERP_WITH_MPI
  if (!g_mpi || g_size == 1) return value;
  unsigned long long n = value.size();
  MPI_Request r;
  MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &r);
  wait(r);
  std::string out = g_rank == 0 ? value : std::string(n, '\0');
  if (n > 0) {
    MPI_Ibcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD, &r);
    wait(r);
  }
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
    MPI_Request req;
    MPI_Igather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
    wait(req);
    std::string all;
    if (g_rank == 0) {
      int total = 0;
      for (std::size_t r = 0; r < sizes.size(); ++r) offsets[r] = total, total += sizes[r];
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Igatherv(value.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                 MPI_COMM_WORLD, &req);
    wait(req);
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

void send(int dest, int tag, const std::string& payload) {
  NERP_CHECK(dest >= 0 && dest < g_size && dest != g_rank,
             "dist::send: no rank " + std::to_string(dest) + " to send to from rank " +
                 std::to_string(g_rank) + " of " + std::to_string(g_size));
#ifdef NERP_WITH_MPI
  MPI_Request r;
  MPI_Isend(payload.data(), static_cast<int>(payload.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD,
            &r);
  wait(r);
#else
  (void)tag;
  (void)payload;
#endif
}

std::optional<Message> try_receive() {
#ifdef NERP_WITH_MPI
  if (!g_mpi || g_size == 1) return std::nullopt;
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
  if (!flag) return std::nullopt;
  int n = 0;
  MPI_Get_count(&status, MPI_CHAR, &n);
  Message m;
  m.source = status.MPI_SOURCE;
  m.tag = status.MPI_TAG;
  m.payload.resize(static_cast<std::size_t>(n));
  // The probed message is there: this receive does not wait.
  MPI_Recv(m.payload.data(), n, MPI_CHAR, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
#else
  return std::nullopt;
#endif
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
  throw_if_any(broadcast(verdict));
}

void allreduce_sum(float* values, std::size_t count) {
#ifdef NERP_WITH_MPI
  if (!g_mpi || g_size == 1 || count == 0) return;
  MPI_Request r;
  MPI_Iallreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD,
                 &r);
  wait(r);
#else
  (void)values;
  (void)count;
#endif
}

void check_all(const std::string& error) {
  const std::vector<std::string> all = gather(error);
  std::string verdict;
  for (std::size_t r = 0; r < all.size() && verdict.empty(); ++r)
    if (!all[r].empty()) verdict = (r == 0 ? "" : "rank " + std::to_string(r) + ": ") + all[r];
  throw_if_any(broadcast(verdict));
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
