#pragma once
// The processes of one job (issue 20; docs/design.md §16): MPI when nerp was built with it
// (NERP_MPI) and the process was started by mpirun or Slurm's srun, else a job of one. The only
// file that includes mpi.h is core/distributed.cpp, so no MPI type reaches any header and a
// build without MPI runs everything on one process as before.
//
// Collective calls (barrier, broadcast, gather, check_same, check_all, allreduce_sum) must be
// reached by every rank in the same order. Every wait (collective or point-to-point) sleeps between
// tests of its request instead of spinning as Open MPI's blocking calls do: a rank that waits for
// another must not take the core that the other's worker threads compute on (2 ranks on 2 cores,
// §16).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace nerp::dist {

// Starts MPI when the environment says mpirun/srun launched this process (OMPI_COMM_WORLD_SIZE,
// PMI_SIZE, PMIX_RANK); call once at the top of main. Without that, or without MPI in the
// build, the job is this process alone.
void init(int* argc, char*** argv);
// Ends MPI (when it was started); call before main returns.
void finalize();

int rank();      // 0 .. size() - 1
int size();      // processes in the job
bool is_root();  // rank() == 0
bool built_with_mpi();

void barrier();
// Rank 0's `value` on every rank.
std::string broadcast(const std::string& value);
// Every rank's `value` in rank order on rank 0; empty elsewhere.
std::vector<std::string> gather(const std::string& value);
// throws: nerp::Error on every rank, naming the first rank whose `value` differs from rank 0's,
//         when they are not all equal (`what` says what was compared, e.g. "the datagen config").
void check_same(const std::string& what, const std::string& value);
// Whether check_same or check_all has thrown on this rank: every rank then holds the same error
// and ends on its own. An error that was not agreed (one rank's) must end the job with abort():
// the other ranks would wait for this one in their next collective call.
bool error_agreed();

// Every rank's `values` summed element by element, in place on every rank (MPI_Allreduce: the
// same bytes on every rank; for a given number of ranks the same bytes on every run).
//   requires: every rank passes as many values.
void allreduce_sum(float* values, std::size_t count);

// Agrees on the outcome of a step every rank took on its own (loading inputs, checking a folder):
// `error` is this rank's error message, "" when its step went well.
//   throws: nerp::Error on every rank when any rank's error is not empty: the first such rank's
//           message ("rank R: " before it when R != 0), so that no rank goes on to a collective
//           call that the failed one never reaches.
void check_all(const std::string& error);

// Point to point (the work queue of core/work_queue.h). Tags are the caller's (0 .. 32767);
// messages from one rank to another arrive in the order they were sent.
struct Message {
  int source = -1;
  int tag = 0;
  std::string payload;
};
// Sends `payload` to rank `dest`; returns when it is delivered or buffered (waits sleeping).
//   requires: 0 <= dest < size(), dest != rank().
void send(int dest, int tag, const std::string& payload);
// A message that has arrived from any rank with any tag, without waiting; nullopt when none
// has (always without MPI).
std::optional<Message> try_receive();

// Prints "nerp (rank R of N): error: message" and ends the whole job (MPI_Abort with `code`);
// without MPI, exits the process with `code`.
[[noreturn]] void abort(const std::string& message, int code);

}  // namespace nerp::dist
