// Initial-condition generation for grids 64^3 to 256^3: the stages of the CDM sphere
// (white noise + forward FFT + spectrum, the Hoffman-Ribak constraint, the three
// displacement transforms) and the whole protogal-ics cdm-sphere model at 4000 + 4000.
// The c2r plan is made once per field and reused by all four inverse transforms; the
// "plan_s" counter is the cost of making one FFTW_ESTIMATE plan of that size, for scale.
// Memory: the resident set while the field and its displacements are alive, minus the
// resident set before (from /proc/self/statm).
#include <benchmark/benchmark.h>
#include <fftw3.h>
#include <unistd.h>

#include <cstdio>

#include <chrono>

#include "cdm.hpp"
#include "linear_field.hpp"

using namespace protogal;

namespace {

double resident_mb() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  long pages = 0, resident = 0;
  if (f) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void BM_FieldAndDisplacements(benchmark::State& state) {
  const int n = int(state.range(0));
  const PowerSpectrum P = PowerSpectrum::bbks(0.5, 1.0, 0.7);
  double live = 0;
  for (auto _ : state) {
    const double before = resident_mb();
    LinearField f(n, 6.0, P, 1);
    f.constrain_filtered_value(0.73, 3 * P.sigma(0.73));
    auto s = f.displacement();
    benchmark::DoNotOptimize(s[0].data());
    live = resident_mb() - before;
  }
  // One plan of this size, made and destroyed (the field makes two: r2c once, c2r reused).
  std::vector<double> x(size_t(n) * n * n);
  std::vector<fftw_complex> k(size_t(n) * n * (n / 2 + 1));
  const auto t0 = std::chrono::steady_clock::now();
  fftw_plan p = fftw_plan_dft_c2r_3d(n, n, n, k.data(), x.data(), FFTW_ESTIMATE);
  state.counters["plan_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fftw_destroy_plan(p);
  state.counters["cells_per_s"] = benchmark::Counter(double(n) * n * n * double(state.iterations()),
                                                     benchmark::Counter::kIsRate);
  state.counters["memory_MB"] = live;
  state.counters["bytes_per_cell"] = live * 1024 * 1024 / (double(n) * n * n);
}

void BM_CdmSphereModel(benchmark::State& state) {
  Parameters prm;
  cdm_declare_params(prm);
  prm.set("CDM", "grid", std::to_string(state.range(0)));
  prm.resolve();
  for (auto _ : state) {
    Snapshot s = cdm_make(prm);
    benchmark::DoNotOptimize(s.particles.pos.data());
  }
}

}  // namespace

BENCHMARK(BM_FieldAndDisplacements)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_CdmSphereModel)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
