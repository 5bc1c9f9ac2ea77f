#include "processes.hpp"

#include <cstdio>
#include <cstdlib>

#include "log.hpp"

#ifdef PROTOGAL_HAVE_MPI
#include <mpi.h>
#endif

namespace protogal {

namespace {

/// The launchers' own variables: OpenMPI's mpirun, PMIx (OpenMPI 5, Slurm) and MPICH's hydra.
bool started_by_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

bool ProcessGroup::built_with_mpi() {
#ifdef PROTOGAL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

ProcessGroup::ProcessGroup(int& argc, char**& argv) {
#ifdef PROTOGAL_HAVE_MPI
  if (!started_by_launcher()) return;
  int provided = 0;
  // OpenMP threads inside each process; only the main thread calls MPI.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  entered_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (rank_ != 0) log::set_level(log::Level::error);
#else
  (void)argc;
  (void)argv;
#endif
}

ProcessGroup::~ProcessGroup() {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_) MPI_Finalize();
#endif
}

int refuse_several_processes(const ProcessGroup& processes, const std::string& program) {
  if (processes.size() == 1) return 0;
  if (processes.rank() == 0)
    std::fprintf(stderr,
                 "%s: error: started as %d processes, but it runs on one process for now (several processes are "
                 "issue 15): start it once, and OMP_NUM_THREADS threads share its work\n",
                 program.c_str(), processes.size());
  return 2;
}

}  // namespace protogal
