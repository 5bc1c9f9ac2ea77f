#include "statistics.hpp"

#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"

namespace protogal {

GlobalStats compute_global_stats(const ParticleStore& p, const ProcessGroup& processes) {
  GlobalStats s;
  s.n = p.size();
  s.n_gas = p.count(type_gas);
  for (size_t i = 0; i < p.size(); ++i) {
    const double m = p.mass[i];
    s.mass += m;
    s.kinetic += 0.5 * m * p.vel[i].squaredNorm();
    s.potential += 0.5 * m * p.pot[i];
    s.momentum += m * p.vel[i];
    s.momentum_scale += m * p.vel[i].norm();
    s.angular_momentum += m * p.pos[i].cross(p.vel[i]);
  }
  for (size_t i = 0; i < s.n_gas; ++i) s.thermal += p.mass[i] * p.internal_energy[i];
  auto [mx, m] = p.mass_moment();
  std::vector<double> sums = {s.mass,          s.kinetic, s.potential,   s.thermal,     s.momentum_scale,
                              s.momentum[0],   s.momentum[1], s.momentum[2], s.angular_momentum[0],
                              s.angular_momentum[1], s.angular_momentum[2], mx[0], mx[1], mx[2], m,
                              double(s.n),     double(s.n_gas)};
  processes.sum_in_rank_order(sums);
  s.mass = sums[0];
  s.kinetic = sums[1];
  s.potential = sums[2];
  s.thermal = sums[3];
  s.momentum_scale = sums[4];
  s.momentum = Vec3(sums[5], sums[6], sums[7]);
  s.angular_momentum = Vec3(sums[8], sums[9], sums[10]);
  mx = Vec3(sums[11], sums[12], sums[13]);
  m = sums[14];
  s.centre_of_mass = m > 0 ? Vec3(mx / m) : Vec3::Zero();
  s.n = uint64_t(sums[15]);
  s.n_gas = uint64_t(sums[16]);
  return s;
}

void ConservationGuard::declare(Parameters& p) {
  p.declare({.section = "Statistics", .key = "energy_warning", .type = ParamType::real, .default_value = "0.05",
             .doc = "warn once when the energy error (E_tot + E_rad, + E_LI in comoving runs) exceeds this fraction "
                    "of |E_tot| at the start (comoving: of the largest |E_pot|); not in runs with merging",
             .min = 0.0});
  p.declare({.section = "Statistics", .key = "energy_limit", .type = ParamType::real, .default_value = "0",
             .doc = "stop the run (exit status 4) when the energy error exceeds this fraction (0: never)", .min = 0.0});
  p.declare({.section = "Statistics", .key = "momentum_warning", .type = ParamType::real, .default_value = "0.01",
             .doc = "warn once when |p - p(0)| exceeds this fraction of sum m |v|", .min = 0.0});
  p.declare({.section = "Statistics", .key = "momentum_limit", .type = ParamType::real, .default_value = "0",
             .doc = "stop the run (exit status 4) when |p - p(0)| exceeds this fraction of sum m |v| (0: never)",
             .min = 0.0});
}

ConservationGuard ConservationGuard::from(const Parameters& p, bool check_energy, bool warns) {
  ConservationGuard g;
  g.check_energy_ = check_energy;
  g.warns_ = warns;
  g.energy_warning_ = p.real("Statistics", "energy_warning");
  g.energy_limit_ = p.real("Statistics", "energy_limit");
  g.momentum_warning_ = p.real("Statistics", "momentum_warning");
  g.momentum_limit_ = p.real("Statistics", "momentum_limit");
  return g;
}

std::string ConservationGuard::check(const GlobalStats& s, double time, bool comoving) {
  const double energy = s.total() + s.radiated + s.layzer_irvine;
  if (!started) {
    started = true;
    reference_energy = energy;
    reference_momentum = s.momentum;
    energy_scale = std::fabs(s.total());
  }
  if (comoving) energy_scale = std::max(energy_scale, std::fabs(s.potential));
  const double de = energy_scale > 0 ? std::fabs(energy - reference_energy) / energy_scale : 0.0;
  const double dp = s.momentum_scale > 0 ? (s.momentum - reference_momentum).norm() / s.momentum_scale : 0.0;
  auto over = [&](const char* what, double err, double warning, double limit, bool& warned) -> std::string {
    if (limit > 0 && err > limit)
      return log::format("at time %.6g the %s error %.3g exceeds Statistics:%s_limit %g", time, what, err, what, limit);
    if (warning > 0 && err > warning && !warned) {
      warned = true;
      if (warns_)
        log::warn(log::format("at time %.6g the %s error %.3g exceeds Statistics:%s_warning %g (warned once)", time,
                              what, err, what, warning));
    }
    return "";
  };
  std::string stop = check_energy_ ? over("energy", de, energy_warning_, energy_limit_, warned_energy) : "";
  if (stop.empty()) stop = over("momentum", dp, momentum_warning_, momentum_limit_, warned_momentum);
  return stop;
}

void LayzerIrvine::update(GlobalStats& s, const ParticleStore& p, const ProcessGroup& processes, double t, double a,
                          const Background& bg, double gamma, bool vacuum) {
  const double H0 = bg.H0();
  std::vector<double> mx2{0.0};
  if (vacuum)
    for (size_t i = 0; i < p.size(); ++i) mx2[0] += p.mass[i] * (p.pos[i] - s.centre_of_mass).squaredNorm();
  processes.sum_in_rank_order(mx2);
  s.kinetic /= a * a;
  s.potential = (s.potential - 0.25 * bg.cosmology().omega0 * H0 * H0 * mx2[0]) / a;
  s.scale_factor = a;
  const double integrand = 2 * s.kinetic + s.potential + 3 * (gamma - 1) * s.thermal;
  if (started) integral += 0.5 * (integrand + last_integrand) * (t - last_time);
  started = true;
  last_integrand = integrand;
  last_time = t;
  s.layzer_irvine = integral;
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
  if (resume) {
    resume_appended_csv(out_, path, resume_bytes);
    bytes_ = resume_bytes;
  } else {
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
    create_appended_csv(out_, path, head);
    bytes_ = head.size();
  }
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
