// Friends-of-friends at N = 10^6: linking (tree build, ball queries, union-find) in
// particles per second, for a uniform periodic box and for a clustered set (half the
// particles in 2000 Plummer clumps), b = 0.2 of the mean separation.
#include <benchmark/benchmark.h>
#include <gsl/gsl_rng.h>

#include <cmath>

#include "fof.hpp"
#include "placement.hpp"

using namespace protogal;

namespace {

std::vector<Vec3> points(size_t n, bool clustered) {
  Rng rng(9);
  std::vector<Vec3> pos(n);
  std::vector<Vec3> centres(2000);
  for (auto& c : centres) c = Vec3(gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()));
  for (size_t i = 0; i < n; ++i) {
    if (clustered && i % 2) {
      const double q = gsl_rng_uniform_pos(rng.get());
      const double r = std::min(0.003 / std::sqrt(std::pow(q, -2.0 / 3.0) - 1), 0.03);
      pos[i] = centres[i % centres.size()] + r * random_direction(rng.get());
      for (int d = 0; d < 3; ++d) pos[i][d] -= std::floor(pos[i][d]);
    } else {
      pos[i] = Vec3(gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()));
    }
  }
  return pos;
}

void run(benchmark::State& state, bool clustered) {
  const size_t n = size_t(state.range(0));
  const auto pos = points(n, clustered);
  const double l = 0.2 / std::cbrt(double(n));
  size_t groups = 0;
  for (auto _ : state) {
    const auto root = fof_roots(pos, l, 1.0);
    groups = 0;
    for (size_t i = 0; i < n; ++i) groups += root[i] == i;
    benchmark::DoNotOptimize(groups);
  }
  state.counters["particles_per_s"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["components"] = double(groups);
}

void BM_FofUniform(benchmark::State& s) { run(s, false); }
void BM_FofClustered(benchmark::State& s) { run(s, true); }

}  // namespace

BENCHMARK(BM_FofUniform)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FofClustered)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
