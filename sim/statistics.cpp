#include "statistics.hpp"

#include <filesystem>

#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"

namespace protogal {

GlobalStats compute_global_stats(const ParticleStore& p) {
  GlobalStats s;
  s.n = p.size();
  s.n_gas = p.count(type_gas);
  for (size_t i = 0; i < p.size(); ++i) {
    const double m = p.mass[i];
    s.mass += m;
    s.kinetic += 0.5 * m * p.vel[i].squaredNorm();
    s.potential += 0.5 * m * p.pot[i];
    s.momentum += m * p.vel[i];
    s.angular_momentum += m * p.pos[i].cross(p.vel[i]);
  }
  for (size_t i = 0; i < s.n_gas; ++i) s.thermal += p.mass[i] * p.internal_energy[i];
  s.centre_of_mass = p.centre_of_mass();
  return s;
}

const std::vector<std::string>& StatisticsFile::columns() {
  static const std::vector<std::string> c = {
      "time", "E_kin", "E_pot", "E_th", "E_tot", "p_x", "p_y", "p_z", "L_x", "L_y", "L_z",
      "x_cm", "y_cm", "z_cm", "N", "N_gas", "levels", "dt_min", "E_rad", "wall_s", "a", "z", "E_LI"};
  return c;
}

void StatisticsFile::open(const std::string& path, const UnitSystem& u, uint64_t resume_bytes, bool resume,
                          const std::string& cooling) {
  path_ = path;
  namespace fs = std::filesystem;
  if (resume) {
    std::error_code ec;
    if (!fs::exists(path) || fs::file_size(path, ec) < resume_bytes)
      throw InputError("'" + path + "': statistics file shorter than at the checkpoint; cannot resume");
    fs::resize_file(path, resume_bytes, ec);
    if (ec) throw InputError("cannot truncate '" + path + "': " + ec.message());
    out_.open(path, std::ios::app);
    bytes_ = resume_bytes;
  } else {
    out_.open(path, std::ios::trunc);
    const std::string head = csv_header(
        {"protogal statistics: one row per synchronisation point",
         log::format("units: internal (length %.6e cm, mass %.6e g, velocity %.6e cm/s, time %.6e s, G = %.10g); "
                     "energies in mass*velocity^2 (E_th = sum m u over the gas; E_tot = E_kin + E_pot + E_th; E_rad = energy radiated so far, E_tot + E_rad is conserved), momenta in mass*velocity, L in mass*length*velocity; "
                     "E_pot = 1/2 sum m phi; levels = occupied time bins; wall_s in seconds. Comoving runs: time = ln a, "
                     "positions comoving, velocity variable w = a^2 dx/dt (momenta and L in it); E_kin, E_pot are the physical "
                     "peculiar energies (E_pot with the background's potential), E_LI = int (2 E_kin + E_pot + 3 (gamma-1) E_th) "
                     "dln a, and E_tot + E_rad + E_LI is conserved (Layzer-Irvine)",
                     u.length_cm, u.mass_g, u.velocity_cm_per_s, u.time_s(), u.G),
         "cooling: " + cooling},
        columns());
    out_ << head;
    bytes_ = head.size();
  }
  if (!out_) throw InputError("cannot write '" + path + "'");
}

void StatisticsFile::write(double time, const GlobalStats& s, double wall) {
  const std::string row = csv_row({time, s.kinetic, s.potential, s.thermal, s.total(), s.momentum[0], s.momentum[1],
                                   s.momentum[2], s.angular_momentum[0], s.angular_momentum[1],
                                   s.angular_momentum[2], s.centre_of_mass[0], s.centre_of_mass[1],
                                   s.centre_of_mass[2], double(s.n), double(s.n_gas), double(s.levels),
                                   s.dt_min, s.radiated, wall, s.scale_factor, 1 / s.scale_factor - 1,
                                   s.layzer_irvine});
  out_ << row;
  out_.flush();
  bytes_ += row.size();
}

}  // namespace protogal
