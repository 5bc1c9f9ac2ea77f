// Cooling integrator throughput: exact isochoric steps (with a constant external du/dt) per
// second for gas spread over 10^4-10^8 K and 10^-6-10^2 cm^-3, for the built-in primordial
// function and the paper's 0.1-solar Sutherland & Dopita table (data/sd93/m-10.cie).
#include <benchmark/benchmark.h>
#include <gsl/gsl_rng.h>

#include <cmath>

#include "cooling/cooling.hpp"
#include "data_files.hpp"

using namespace protogal;

namespace {

void run(benchmark::State& state, const CoolingTable& table) {
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  const size_t n = 100000;
  std::vector<double> u(n), rho(n), dt(n);
  for (size_t i = 0; i < n; ++i) {
    u[i] = table.internal_energy(std::pow(10.0, 4 + 4 * gsl_rng_uniform(rng)));
    rho[i] = 2.2e-24 * std::pow(10.0, -6 + 8 * gsl_rng_uniform(rng));
    dt[i] = table.cooling_time(u[i], rho[i]) * std::pow(10.0, -2 + 4 * gsl_rng_uniform(rng));
  }
  gsl_rng_free(rng);
  double sink = 0;
  for (auto _ : state)
    for (size_t i = 0; i < n; ++i) sink += table.integrate(u[i], rho[i], dt[i], 0.01 * u[i] / dt[i], 0.0);
  benchmark::DoNotOptimize(sink);
  state.counters["particles_per_s"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_CoolingPrimordial(benchmark::State& state) { run(state, CoolingTable::primordial(0.76)); }
void BM_CoolingSD93(benchmark::State& state) {
  run(state, CoolingTable::sutherland_dopita(resolve_data_file("m-10", kCoolingTables, "bench")));
}

}  // namespace

BENCHMARK(BM_CoolingPrimordial)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoolingSD93)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
