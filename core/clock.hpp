// Wall and CPU clocks of a run, and the timer that adds a scope's wall time to a total.
#pragma once
#include <sys/resource.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <chrono>

namespace protogal {

inline double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline double process_cpu_seconds() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_utime.tv_sec + 1e-6 * r.ru_utime.tv_usec + r.ru_stime.tv_sec + 1e-6 * r.ru_stime.tv_usec;
}

inline int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

class ScopedTimer {
 public:
  explicit ScopedTimer(double& acc) : acc_(acc), t0_(now_seconds()) {}
  ~ScopedTimer() { acc_ += now_seconds() - t0_; }

 private:
  double& acc_;
  double t0_;
};

}  // namespace protogal
