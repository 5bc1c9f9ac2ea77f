// The processes of a run: one, or the R that mpirun started (issue 15). MPI is entered only
// when a launcher started this process (or in an MPI build's test of itself), so every tool
// run on its own behaves as in a build without MPI. Built with MPI when CMake finds it
// (-DPROTOGAL_MPI=OFF builds without).
#pragma once
#include <string>

namespace protogal {

class ProcessGroup {
 public:
  /// Enters MPI when a launcher (mpirun, srun) started this process.
  ProcessGroup(int& argc, char**& argv);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Whether this build can run on several processes at all.
  static bool built_with_mpi();

 private:
  bool entered_ = false;
  int rank_ = 0, size_ = 1;
};

/// For a program that runs on one process: started as several, rank 0 says so in one line
/// and every rank gets exit status 2; 0 when there is one process.
int refuse_several_processes(const ProcessGroup& processes, const std::string& program);

}  // namespace protogal
