#include "evrard.hpp"

#include <cmath>

#include "log.hpp"
#include "placement.hpp"

namespace protogal {

void evrard_declare_params(Parameters& p) {
  p.declare({.section = "Evrard", .key = "N", .type = ParamType::integer, .default_value = "4000",
             .doc = "number of gas particles (the paper: 4000)", .min = 1.0, .max = 2e9});
  p.declare({.section = "Evrard", .key = "u0", .type = ParamType::real, .default_value = "0.05",
             .unit = "G M / R", .doc = "initial specific internal energy, the same for every particle", .min = 0.0});
  p.declare({.section = "Evrard", .key = "seed", .type = ParamType::integer, .default_value = "1",
             .doc = "random seed (placement: random)", .min = 0.0});
  p.declare({.section = "Evrard", .key = "placement", .type = ParamType::string, .default_value = "grid",
             .doc = "grid: stretched cubic lattice, r = R s^(3/2) (quiet start); random: Monte Carlo radii",
             .choices = {"grid", "random"}});
  p.declare({.section = "Evrard", .key = "neighbours", .type = ParamType::real, .default_value = "64",
             .doc = "neighbour number for the initial smoothing-length estimate from the analytic density",
             .min = 1.0});
}

Snapshot evrard_make(const Parameters& prm) {
  const size_t n = static_cast<size_t>(prm.integer("Evrard", "N"));
  const bool grid = prm.string("Evrard", "placement") == "grid";
  Rng rng(static_cast<unsigned long>(prm.integer("Evrard", "seed")));
  auto radius = [](double q) { return std::sqrt(q); };  // M(<r) = r^2
  std::vector<Vec3> pos = grid ? place_stretched_grid(n, radius) : place_random(n, radius, rng.get());
  Snapshot snap;
  ParticleStore& p = snap.particles;
  p.resize(n, n);
  const double m = 1.0 / double(n), ngb = prm.real("Evrard", "neighbours");
  for (size_t i = 0; i < n; ++i) {
    p.type[i] = type_gas;
    p.softening_class[i] = type_gas;
    p.id[i] = i + 1;
    p.mass[i] = m;
    p.pos[i] = pos[i];
    p.internal_energy[i] = prm.real("Evrard", "u0");
    const double r = std::max(pos[i].norm(), 1e-6);
    const double rho = 1.0 / (2 * M_PI * r);
    p.density[i] = rho;
    // (4 pi / 3) (2h)^3 rho = N_ngb m: a starting value; the simulator solves for h.
    p.smoothing_length[i] = 0.5 * std::cbrt(3 * ngb * m / (4 * M_PI * rho));
  }
  if (!grid) {
    Vec3 xmean = Vec3::Zero();
    for (const auto& x : p.pos) xmean += x / double(n);
    for (auto& x : p.pos) x -= xmean;
  }
  snap.header.units.G = 1.0;
  log::info(log::format("Evrard sphere: %zu gas particles (%s), u0 = %g, KS distance of M(<r) = %.2e", n,
                        grid ? "stretched grid" : "random", prm.real("Evrard", "u0"),
                        ks_distance(p.pos, [](double r) { return std::min(1.0, r * r); })));
  return snap;
}

}  // namespace protogal
