#include "power.hpp"

#include "error.hpp"
#include "log.hpp"
#include "mesh.hpp"
#include "units.hpp"

namespace protogal {

void power_declare_params(Parameters& p) {
  p.declare({.section = "Power", .key = "mesh", .type = ParamType::integer, .default_value = "256",
             .doc = "mesh cells per side (even); with tsc, four cells per mean particle spacing keep the aliasing "
                    "below 0.3% of P under half the particles' Nyquist frequency (docs/physics.md#power-spectrum)",
             .min = 4.0, .max = 4096.0});
  p.declare({.section = "Power", .key = "assignment", .type = ParamType::string, .default_value = "tsc",
             .doc = "mass assignment on two interlaced meshes: tsc (triangular-shaped cloud) or cic (cloud in cell); "
                    "its window is divided out",
             .choices = {"cic", "tsc"}});
  p.declare({.section = "Power", .key = "fold", .type = ParamType::integer, .default_value = "4",
             .doc = "folding factor: each further level measures the box folded onto 1/fold of itself", .min = 2.0,
             .max = 64.0});
  p.declare({.section = "Power", .key = "levels", .type = ParamType::integer, .default_value = "2",
             .doc = "estimates in all (1: the mesh alone, up to its Nyquist frequency; each level above reaches fold "
                    "times further)",
             .min = 1.0, .max = 8.0});
  p.declare({.section = "Power", .key = "shot_noise", .type = ParamType::boolean, .default_value = "true",
             .doc = "subtract the Poisson shot noise sum(m^2)/(sum m)^2 V (false for particles still on a lattice, "
                    "whose discreteness noise is not Poisson)"});
  p.declare({.section = "Power", .key = "types", .type = ParamType::string, .default_value = "all",
             .doc = "which particles: all (total matter), dm (every non-gas type) or gas",
             .choices = {"all", "dm", "gas"}});
}

CsvTable snapshot_power(const Parameters& prm, const Snapshot& snap, const std::string& source) {
  const SnapshotHeader& h = snap.header;
  if (!(h.box_size > 0))
    throw InputError("'" + source + "': not a periodic snapshot (Header/BoxSize is 0): P(k) needs a periodic box");
  const ParticleStore& p = snap.particles;
  const std::string types = prm.string("Power", "types");
  std::vector<uint32_t> which;
  if (types != "all") {
    for (uint32_t i = 0; i < p.size(); ++i)
      if ((p.type[i] == type_gas) == (types == "gas")) which.push_back(i);
    if (which.empty()) throw InputError("'" + source + "': no particles of Power:types " + types);
  }
  const int n = static_cast<int>(prm.integer("Power", "mesh"));
  if (n % 2) throw InputError(log::format("Power:mesh must be even (it is %d)", n));
  const auto est = particle_power(p, which, h.box_size, n, mesh_assignment(prm.string("Power", "assignment")),
                                  static_cast<int>(prm.integer("Power", "fold")),
                                  static_cast<int>(prm.integer("Power", "levels")), prm.boolean("Power", "shot_noise"));
  // Cosmological files measure lengths in UnitLength/h, so length_cm / Mpc is already Mpc/h.
  const double mpc = h.units.length_cm / constants::Mpc_cm;
  const std::string unit = h.has_cosmology ? "Mpc/h" : "Mpc", kunit = h.has_cosmology ? "h/Mpc" : "1/Mpc";
  CsvTable t;
  t.comments = {log::format("matter power spectrum of %s (%s particles) at time %.6g (z = %g), box %.6g %s",
                            source.c_str(), types.c_str(), h.time, h.redshift, h.box_size * mpc, unit.c_str()),
                log::format("k in %s, P and shot_noise in (%s)^3 (shot noise %s); mesh %d^3 %s, interlaced, window divided out; "
                            "folded %d times by %d beyond half the mesh's Nyquist frequency; modes: independent modes",
                            kunit.c_str(), unit.c_str(), prm.boolean("Power", "shot_noise") ? "subtracted" : "kept", n,
                            prm.string("Power", "assignment").c_str(), int(prm.integer("Power", "levels")) - 1,
                            int(prm.integer("Power", "fold")))};
  t.columns = {"k", "P", "shot_noise", "modes"};
  const double vol = mpc * mpc * mpc;
  for (const auto& e : est) t.rows.push_back({e.k / mpc, e.power * vol, e.shot_noise * vol, double(e.modes)});
  return t;
}

}  // namespace protogal
