// SPH throughput: density (smoothing-length solve) and force loop for every particle of an
// Evrard sphere (stretched grid), N = 1e4 and 1e5, 64 neighbours. Reported as particle
// updates per second; the first iteration starts from the initial-conditions estimate of h,
// later ones from the converged h (as in a running simulation).
#include <benchmark/benchmark.h>

#include <numeric>

#include "domain.hpp"
#include "evrard.hpp"
#include "hydro/sph.hpp"
#include "log.hpp"

using namespace protogal;

namespace {

struct Setup {
  ParticleStore p;
  Octree tree;
  SphState now;
  SphForceTerms terms;
  HydroParams prm;
  std::vector<uint32_t> all;
};

Setup make(size_t n) {
  log::set_level(log::Level::warn);
  Parameters ic;
  evrard_declare_params(ic);
  ic.set("Evrard", "N", std::to_string(n));
  ic.resolve();
  Setup s;
  s.p = evrard_make(ic).particles;
  sort_along_curve(s.p, ProcessGroup{});  // as protogal-sim holds it: the tree reads the store
  for (size_t i = 0; i < n; ++i) s.p.vel[i] = -0.3 * s.p.pos[i];  // a converging flow, so viscosity acts
  s.tree.build(s.p.pos, s.p.mass, std::vector<double>(n, 0.1), 16);
  s.now.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s.now.v[i] = s.p.vel[i];
    s.now.u[i] = s.p.internal_energy[i];
    s.now.h[i] = s.p.smoothing_length[i];
  }
  s.all.resize(n);
  std::iota(s.all.begin(), s.all.end(), 0u);
  sph_density(s.p, s.tree, s.all, s.prm, Frame{}, s.now);
  s.terms = equation_of_state(s.now, s.p, s.prm);
  return s;
}

void BM_SphDensity(benchmark::State& state) {
  Setup s = make(static_cast<size_t>(state.range(0)));
  HydroStats st;
  for (auto _ : state) st = sph_density(s.p, s.tree, s.all, s.prm, Frame{}, s.now);
  state.counters["updates_per_s"] = benchmark::Counter(double(s.all.size()) * double(state.iterations()),
                                                       benchmark::Counter::kIsRate);
  state.counters["iterations_per_particle"] = double(st.density_iterations) / double(s.all.size());
}

void BM_SphForces(benchmark::State& state) {
  Setup s = make(static_cast<size_t>(state.range(0)));
  HydroStats st;
  for (auto _ : state) st = sph_forces(s.p, s.tree, s.all, s.prm, Frame{}, s.now, s.terms);
  state.counters["updates_per_s"] = benchmark::Counter(double(s.all.size()) * double(state.iterations()),
                                                       benchmark::Counter::kIsRate);
  state.counters["pairs_per_particle"] = double(st.neighbour_pairs) / double(s.all.size());
}

}  // namespace

BENCHMARK(BM_SphDensity)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SphForces)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
