// Cooling integrator throughput: exact isochoric steps (with a constant external du/dt) per
// second for gas spread over 10^4-10^8 K and 10^-6-10^2 cm^-3, for the built-in primordial
// function and the paper's 0.1-solar Sutherland & Dopita table (data/sd93/m-10.cie); the
// primordial steps with Compton exchange at z = 5 as the galaxy runs take them
// (pipelines/galaxy/sim.yml); and T(u) alone, which that exchange and merging call.
#include <benchmark/benchmark.h>
#include <gsl/gsl_rng.h>

#include <cmath>

#include "cooling/cooling.hpp"
#include "data_files.hpp"

using namespace protogal;

namespace {

void run(benchmark::State& state, const CoolingTable& table, double compton_redshift = -1) {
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
    for (size_t i = 0; i < n; ++i) sink += table.integrate(u[i], rho[i], dt[i], 0.01 * u[i] / dt[i], 0.0, compton_redshift);
  benchmark::DoNotOptimize(sink);
  state.counters["particles_per_s"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_CoolingPrimordial(benchmark::State& state) { run(state, CoolingTable::primordial(0.76)); }
void BM_CoolingSD93(benchmark::State& state) {
  run(state, CoolingTable::sutherland_dopita(resolve_data_file("m-10", kCoolingTables, "bench")));
}
void BM_CoolingPrimordialCompton(benchmark::State& state) { run(state, CoolingTable::primordial(0.76), 5.0); }

void BM_CoolingTemperature(benchmark::State& state) {
  const CoolingTable table = CoolingTable::primordial(0.76);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  std::vector<double> u(100000);
  for (double& x : u) x = table.internal_energy(std::pow(10.0, 4 + 4 * gsl_rng_uniform(rng)));
  gsl_rng_free(rng);
  double sink = 0;
  for (auto _ : state)
    for (double x : u) sink += table.temperature(x);
  benchmark::DoNotOptimize(sink);
  state.counters["per_s"] = benchmark::Counter(double(u.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_CoolingPrimordial)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoolingSD93)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoolingPrimordialCompton)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoolingTemperature)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
