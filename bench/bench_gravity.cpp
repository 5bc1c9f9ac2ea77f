// Gravity benchmarks: tree build and force walk at N = 1e5 and 1e6 on a King W0 = 5 model
// (theta 0.5, 0.7, 1.0), and the Plummer speed-goal case of issue 2. Each is reported with
// the accuracy it runs at: median and 99th-percentile relative force error against direct
// summation for 1000 random target particles (direct sum over all N, double precision).
// With PROTOGAL_BENCH_SNAPSHOT=FILE and PROTOGAL_BENCH_SOFTENING=EPS0,EPS1,... (Plummer-
// equivalent, the file's length unit) the same is measured on a snapshot at theta 0.5-1.0,
// e.g. a galaxy at z = 0 with its gas and dark-matter softenings.
#include <benchmark/benchmark.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <numeric>

#include "box.hpp"
#include "domain.hpp"
#include "gravity.hpp"
#include "gravity_direct.hpp"
#include "hydro/sph.hpp"
#include "king.hpp"
#include "log.hpp"
#include "snapshot.hpp"
#include "softening.hpp"

using namespace protogal;

namespace {

// A plain single-precision SoA kernel on these 2 cores reaches this many softened
// interactions per second (issue 2): the ceiling our interaction rate is quoted against.
constexpr double kCeilingInteractionsPerSecond = 3.7e9;

/// The stores in the order protogal-sim holds its particles (along the domains' curve): the
/// tree reads positions and masses from the store, and a store in a random order (the King
/// sampler's) makes the walk at 10^6 13% slower (docs/scaling.md).
ParticleStore as_simulated(ParticleStore p) {
  sort_along_curve(p, ProcessGroup{});
  return p;
}

ParticleStore king_store(size_t n) {
  log::set_level(log::Level::warn);
  return as_simulated(king_particles(n));
}

/// Plummer sphere in Henon units: G = M = 1, scale radius 3 pi / 16, truncated at 99.9% of the mass.
ParticleStore plummer_store(size_t n) {
  ParticleStore p;
  p.resize(n, 0);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 42);
  const double a = 3 * M_PI / 16;
  for (size_t i = 0; i < n; ++i) {
    const double m = 0.999 * gsl_rng_uniform_pos(rng);
    const double r = a / std::sqrt(std::pow(m, -2.0 / 3.0) - 1);
    const double mu = 2 * gsl_rng_uniform(rng) - 1, phi = 2 * M_PI * gsl_rng_uniform(rng);
    const double s = std::sqrt(1 - mu * mu);
    p.type[i] = type_dm;
    p.softening_class[i] = type_dm;
    p.id[i] = i + 1;
    p.mass[i] = 1.0 / double(n);
    p.pos[i] = r * Vec3(s * std::cos(phi), s * std::sin(phi), mu);
  }
  gsl_rng_free(rng);
  return as_simulated(std::move(p));
}

struct Accuracy {
  double median = 0, p99 = 0;
};

/// Errors of `p.acc` against direct summation for 1000 random targets, spline supports `support`.
Accuracy accuracy(const ParticleStore& p, const std::vector<double>& support) {
  std::vector<uint32_t> targets;
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 7);
  for (int k = 0; k < 1000; ++k) targets.push_back(static_cast<uint32_t>(gsl_rng_uniform_int(rng, p.size())));
  gsl_rng_free(rng);
  std::vector<Vec3> acc;
  std::vector<double> pot;
  gravity_direct(p.pos, p.mass, support, 1.0, targets, acc, pot);
  std::vector<double> e;
  for (uint32_t i : targets) e.push_back((p.acc[i] - acc[i]).norm() / acc[i].norm());
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[size_t(0.99 * double(e.size()))]};
}

const ParticleStore& cached(const std::string& model, size_t n) {
  static std::map<std::pair<std::string, size_t>, ParticleStore> cache;
  auto key = std::make_pair(model, n);
  if (!cache.count(key)) cache[key] = model == "plummer" ? plummer_store(n) : king_store(n);
  return cache[key];
}

void run_force(benchmark::State& state, ParticleStore p, const std::array<double, num_types>& eps,
               OpeningCriterion opening) {
  GravityParams gp;
  gp.G = 1;
  gp.theta = double(state.range(1)) / 100.0;
  gp.opening = opening;
  gp.softening = eps;
  Gravity g(gp);
  Octree tree;
  std::vector<uint32_t> all(p.size());
  std::iota(all.begin(), all.end(), 0u);
  if (opening == OpeningCriterion::relative) {  // needs old accelerations
    g.build_tree(tree, p, g.params().static_frame());
    g.compute(p, tree, all, false);
  }
  GravityStats s;
  double build = 0, walk = 0;
  for (auto _ : state) {
    g.build_tree(tree, p, g.params().static_frame());
    s = g.compute(p, tree, all, opening == OpeningCriterion::relative);
    build += s.build_seconds;
    walk += s.walk_seconds;
  }
  const double its = double(state.iterations());
  const double interactions = double(s.node_interactions + s.particle_interactions);
  const Accuracy acc = accuracy(p, g.softening_support(p, g.params().static_frame()));
  state.counters["particles_per_s"] = benchmark::Counter(double(p.size()) * its, benchmark::Counter::kIsRate);
  state.counters["interactions_per_s"] = benchmark::Counter(interactions * its, benchmark::Counter::kIsRate);
  state.counters["interactions_per_particle"] = interactions / double(p.size());
  state.counters["fraction_of_ceiling"] = interactions / (walk / its) / kCeilingInteractionsPerSecond;
  state.counters["build_fraction"] = build / (build + walk);
  state.counters["err_median"] = acc.median;
  state.counters["err_p99"] = acc.p99;
}

std::array<double, num_types> uniform(double eps) {
  std::array<double, num_types> e;
  e.fill(eps);
  return e;
}

size_t n_of(const benchmark::State& state) { return static_cast<size_t>(state.range(0)); }
void BM_KingForce(benchmark::State& state) {
  run_force(state, cached("king", n_of(state)), uniform(0.01), OpeningCriterion::barnes_hut);
}
void BM_PlummerSpeedGoal(benchmark::State& state) {
  run_force(state, cached("plummer", n_of(state)), uniform(0.01), OpeningCriterion::barnes_hut);
}
void BM_PlummerRelative(benchmark::State& state) {
  run_force(state, cached("plummer", n_of(state)), uniform(0.01), OpeningCriterion::relative);
}

/// The snapshot case, when the environment names one (see the top of the file).
void register_snapshot_case() {
  const char* path = std::getenv("PROTOGAL_BENCH_SNAPSHOT");
  if (!path) return;
  const char* list = std::getenv("PROTOGAL_BENCH_SOFTENING");
  if (!list) throw std::runtime_error("PROTOGAL_BENCH_SNAPSHOT needs PROTOGAL_BENCH_SOFTENING=EPS0,EPS1,...");
  std::array<double, num_types> eps{};
  std::stringstream ss(list);
  std::string item;
  for (int t = 0; t < num_types && std::getline(ss, item, ','); ++t) eps[t] = std::stod(item);
  const ParticleStore p = as_simulated(read_snapshot(path).particles);
  benchmark::RegisterBenchmark("BM_SnapshotForce", [p, eps](benchmark::State& state) {
    run_force(state, p, eps, OpeningCriterion::barnes_hut);
  })->ArgsProduct({{int64_t(p.size())}, {50, 70, 85, 100}})->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
}

void BM_TreeBuild(benchmark::State& state) {
  const ParticleStore& p = cached("king", static_cast<size_t>(state.range(0)));
  Octree tree;
  const std::vector<double> h(p.size(), 0.028);
  for (auto _ : state) tree.build(p.pos, p.mass, h, 8);
  state.counters["particles_per_s"] = benchmark::Counter(double(p.size()) * double(state.iterations()),
                                                         benchmark::Counter::kIsRate);
}

/// The first build of a tree, or one after the domains were cut afresh: no earlier order to
/// start the sort from, so the keys are sorted from scratch.
void BM_TreeFirstBuild(benchmark::State& state) {
  const ParticleStore& p = cached("king", static_cast<size_t>(state.range(0)));
  const std::vector<double> h(p.size(), 0.028);
  for (auto _ : state) {
    Octree tree;
    tree.build(p.pos, p.mass, h, 8);
    benchmark::DoNotOptimize(tree);
  }
  state.counters["particles_per_s"] = benchmark::Counter(double(p.size()) * double(state.iterations()),
                                                         benchmark::Counter::kIsRate);
}

/// 64^3 particles (and as many gas particles) of a 100 Mpc/h box displaced to z = 0 by the
/// Zel'dovich approximation: shell-crossed and clustered.
Snapshot clustered_box(bool gas) {
  log::set_level(log::Level::warn);
  Parameters prm;
  box_declare_params(prm);
  prm.set("Box", "N", "64");
  prm.set("Box", "size", "100");
  prm.set("Box", "z_start", "0");
  prm.set("Box", "lpt_order", "1");
  prm.set("Box", "gas", gas ? "true" : "false");
  prm.resolve();
  return box_make(prm);
}

/// Issue 16: one all-active TreePM step (tree build, short-range walk, mesh) on 64^3 dark-
/// matter particles of a 100 Mpc/h box displaced to z = 0 by the Zel'dovich approximation
/// (shell-crossed, clustered), mesh 128^3; range(1) = 0 runs the same particles with the
/// isolated tree (vacuum outside) as the baseline of the same run.
void BM_TreePmBox(benchmark::State& state) {
  static const Snapshot box = clustered_box(false);
  ParticleStore p = as_simulated(box.particles);
  GravityParams gp;
  gp.G = box.header.units.G;
  gp.theta = 0.5;
  gp.softening.fill(0.04 * box.header.box_size / 64);
  gp.pm_mesh = 128;
  Gravity g(gp);
  if (state.range(1)) g.set_periodic(box.header.box_size);
  std::vector<uint32_t> all(p.size());
  std::iota(all.begin(), all.end(), 0u);
  Octree tree;
  for (auto _ : state) {
    g.build_tree(tree, p, gp.static_frame());
    g.compute(p, tree, all, false);
  }
  state.counters["updates_per_s"] = benchmark::Counter(double(p.size()) * double(state.iterations()),
                                                       benchmark::Counter::kIsRate);
}

/// Issue 16: one all-active step of a gas box, 2 x 64^3 particles in 100 Mpc/h displaced
/// to z = 0 (clustered): tree build, TreePM gravity for all, then the SPH density (h from
/// the last iteration's) and forces for the gas. range(1) = 0: the same particles isolated
/// (the tree alone, SPH without the faces), the baseline of the same run.
void BM_TreePmGasBoxStep(benchmark::State& state) {
  static const Snapshot box = clustered_box(true);
  ParticleStore p = as_simulated(box.particles);
  const size_t ng = p.count(type_gas);
  GravityParams gp;
  gp.G = box.header.units.G;
  gp.softening.fill(0.04 * box.header.box_size / 64);
  gp.pm_mesh = 128;
  Gravity g(gp);
  if (state.range(1)) g.set_periodic(box.header.box_size);
  std::vector<uint32_t> all(p.size()), gas(ng);
  std::iota(all.begin(), all.end(), 0u);
  std::iota(gas.begin(), gas.end(), 0u);
  HydroParams hp;
  SphState now;
  now.resize(ng);
  for (size_t i = 0; i < ng; ++i) {
    now.v[i] = p.vel[i];
    now.u[i] = std::max(p.internal_energy[i], 1.0);
  }
  const Frame frame = gp.static_frame();
  Octree tree;
  HydroStats density{}, forces{};
  for (auto _ : state) {
    g.build_tree(tree, p, frame);
    density = sph_density(p, tree, gas, hp, frame, now);
    g.compute(p, tree, all, false);
    forces = sph_forces(p, tree, gas, hp, frame, now, equation_of_state(now, p, hp));
  }
  state.counters["pairs_per_gas"] = double(forces.neighbour_pairs) / double(ng);
  state.counters["h_iterations"] = double(density.density_iterations) / double(ng);
  state.counters["updates_per_s"] = benchmark::Counter(double(p.size()) * double(state.iterations()),
                                                       benchmark::Counter::kIsRate);
}

/// The long-range part alone (TSC assignment, five FFTs, interpolation) of BM_TreePmBox:
/// 64^3 particles on a 128^3 mesh.
void BM_ParticleMesh(benchmark::State& state) {
  static const Snapshot box = clustered_box(false);
  const ParticleMesh pm(128, box.header.box_size, box.header.units.G, 1.5 * box.header.box_size / 128);
  std::vector<uint32_t> all(box.particles.size());
  std::iota(all.begin(), all.end(), 0u);
  std::vector<Vec3> acc(all.size(), Vec3::Zero());
  std::vector<double> pot(all.size(), 0.0);
  const ProcessGroup one_process;
  pm.add_long_range(box.particles, all, acc, pot, one_process);  // the meshes and plans are made at the first call
  for (auto _ : state) pm.add_long_range(box.particles, all, acc, pot, one_process);
  state.counters["updates_per_s"] = benchmark::Counter(double(all.size()) * double(state.iterations()),
                                                       benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_ParticleMesh)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_TreePmGasBoxStep)->Args({64, 1})->Args({64, 0})->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_TreePmBox)->Args({64, 1})->Args({64, 0})->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_TreeBuild)->Arg(8000)->Arg(10000)->Arg(12000)->Arg(16000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TreeFirstBuild)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KingForce)
    ->ArgsProduct({{100000, 1000000}, {50, 70, 100}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();
// Issue 2's speed goal: N = 1e5 Plummer, eps = 0.01, theta = 0.5, all active, tree build
// included: >= 5e5 particles/s with a 99th-percentile force error <= 4e-3.
BENCHMARK(BM_PlummerSpeedGoal)->Args({100000, 50})->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_PlummerRelative)->Args({100000, 50})->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  register_snapshot_case();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
