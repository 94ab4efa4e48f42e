#pragma once
// The processes of one job (issue 20; docs/design.md §16): MPI when nerp was built with it
// (NERP_MPI) and the process was started by mpirun or Slurm's srun, else a job of one. The only
// file that includes mpi.h is core/distributed.cpp, so no MPI type reaches any header and a
// build without MPI runs everything on one process as before.
//
// Collective calls (barrier, broadcast, gather, check_same) must be reached by every rank in the
// same order.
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
// Prints "nerp (rank R of N): error: message" and ends the whole job (MPI_Abort with `code`);
// without MPI, exits the process with `code`.
[[noreturn]] void abort(const std::string& message, int code);

}  // namespace nerp::dist
