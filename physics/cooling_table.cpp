#include "cooling_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "units.hpp"

namespace protogal {

namespace {
constexpr double kHydrogenMass = 1.6735575e-24;  // g (m_H, as in the SD93 densities)
constexpr double kLn10 = 2.302585092994045684;
}

CieAbundances kwh_abundances(double T, double y) {
  const double sqT = std::sqrt(T), T3 = T / 1e3, T6 = T / 1e6;
  const double phi = 1.0 / (1.0 + std::sqrt(T / 1e5));
  const double a_Hp = 8.40e-11 / sqT * std::pow(T3, -0.2) / (1 + std::pow(T6, 0.7));
  const double a_Hep = 1.50e-10 * std::pow(T, -0.6353);
  const double a_d = 1.90e-3 * std::pow(T, -1.5) * std::exp(-470000.0 / T) * (1 + 0.3 * std::exp(-94000.0 / T));
  const double a_Hepp = 3.36e-10 / sqT * std::pow(T3, -0.2) / (1 + std::pow(T6, 0.7));
  const double g_H0 = 5.85e-11 * sqT * std::exp(-157809.1 / T) * phi;
  const double g_He0 = 2.38e-11 * sqT * std::exp(-285335.4 / T) * phi;
  const double g_Hep = 5.68e-12 * sqT * std::exp(-631515.0 / T) * phi;
  CieAbundances a;
  a.n_H0 = a_Hp / (a_Hp + g_H0);
  a.n_Hp = 1 - a.n_H0;
  // KWH96 eqs. 35-37 multiplied through by Gamma_eHe0, so that no rate divides by zero.
  const double B = g_Hep / a_Hepp;
  const double denom = g_He0 * (1 + B) + a_Hep + a_d;
  a.n_Hep = y * g_He0 / denom;
  a.n_He0 = y * (a_Hep + a_d) / denom;
  a.n_Hepp = a.n_Hep * B;
  a.n_e = a.n_Hp + a.n_Hep + 2 * a.n_Hepp;
  return a;
}

double kwh_cooling_rate(double T, double y) {
  const CieAbundances a = kwh_abundances(T, y);
  const double sqT = std::sqrt(T), T3 = T / 1e3, T6 = T / 1e6;
  const double phi = 1.0 / (1.0 + std::sqrt(T / 1e5));
  const double ne = a.n_e;
  const double rec = sqT * std::pow(T3, -0.2) / (1 + std::pow(T6, 0.7));
  const double gff = 1.1 + 0.34 * std::exp(-std::pow(5.5 - std::log10(T), 2) / 3);
  double L = 0;
  L += 7.50e-19 * std::exp(-118348.0 / T) * phi * ne * a.n_H0;                        // excitation H0
  L += 5.54e-17 * std::pow(T, -0.397) * std::exp(-473638.0 / T) * phi * ne * a.n_Hep; // excitation He+
  L += 1.27e-21 * sqT * std::exp(-157809.1 / T) * phi * ne * a.n_H0;                  // ionisation H0
  L += 9.38e-22 * sqT * std::exp(-285335.4 / T) * phi * ne * a.n_He0;                 // ionisation He0
  L += 4.95e-22 * sqT * std::exp(-631515.0 / T) * phi * ne * a.n_Hep;                 // ionisation He+
  L += 8.70e-27 * rec * ne * a.n_Hp;                                                  // recombination H+
  L += 1.55e-26 * std::pow(T, 0.3647) * ne * a.n_Hep;                                 // recombination He+
  L += 3.48e-26 * rec * ne * a.n_Hepp;                                                // recombination He++
  L += 1.24e-13 * std::pow(T, -1.5) * std::exp(-470000.0 / T) * (1 + 0.3 * std::exp(-94000.0 / T)) * ne *
       a.n_Hep;                                                                       // dielectronic He+
  L += 1.42e-27 * gff * sqT * (a.n_Hp + a.n_Hep + 4 * a.n_Hepp) * ne;                 // free-free
  return L;
}

CoolingTable CoolingTable::primordial(double X) {
  CoolingTable t;
  t.X_ = X;
  const double y = (1 - X) / (4 * X);
  // From 10^4 K (where H collisional cooling cuts off; below it the rates fall by hundreds
  // of decades) to 10^9 K; no cooling below the table, as for the SD93 tables.
  for (int k = 0; k <= 500; ++k) {
    const double lT = 4.0 + 0.01 * k, T = std::pow(10.0, lT);
    const CieAbundances a = kwh_abundances(T, y);
    t.logT_.push_back(lT);
    t.logL_.push_back(std::log10(kwh_cooling_rate(T, y)));
    t.mu_.push_back((1 + 4 * y) / (1 + y + a.n_e));
    t.xe_.push_back(a.n_e);
  }
  t.finish();
  return t;
}

CoolingTable CoolingTable::sutherland_dopita(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("Cooling:table: cannot read '" + path + "'");
  CoolingTable t;
  std::string line;
  int lineno = 0;
  double rho24_first = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (v.empty()) {
      // title, column names, blank or tab-only lines
      if (lineno > 4 && line.find_first_not_of(" \t\r") != std::string::npos)
        throw InputError("'" + path + "':" + std::to_string(lineno) + ": not a row of numbers");
      continue;
    }
    if (v.size() != 12)
      throw InputError("'" + path + "':" + std::to_string(lineno) + ": expected the 12 columns of a Sutherland & "
                       "Dopita CIE table, found " + std::to_string(v.size()));
    if (!t.logT_.empty() && !(v[0] > t.logT_.back()))
      throw InputError("'" + path + "':" + std::to_string(lineno) + ": log T not increasing");
    t.logT_.push_back(v[0]);
    t.logL_.push_back(v[4]);
    t.mu_.push_back(v[11] * 1e-24 / kHydrogenMass);
    t.xe_.push_back(v[1] / v[2]);
    if (rho24_first == 0) rho24_first = v[9];
  }
  if (t.logT_.size() < 2) throw InputError("'" + path + "': fewer than two rows of a cooling table");
  t.X_ = kHydrogenMass / (rho24_first * 1e-24);  // rho at n_H = 1 gives the hydrogen mass fraction
  t.finish();
  return t;
}

void CoolingTable::set_gamma(double gamma) {
  gamma_ = gamma;
  finish();
}

void CoolingTable::finish() {
  const size_t n = logT_.size();
  T_.resize(n);
  L_.resize(n);
  u_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    T_[k] = std::pow(10.0, logT_[k]);
    L_[k] = std::pow(10.0, logL_[k]);
    u_[k] = internal_energy(T_[k]);
  }
  ln_u_.resize(n);
  for (size_t k = 0; k < n; ++k) ln_u_[k] = std::log(u_[k]);
  for (size_t k = 1; k < n; ++k)
    if (!(u_[k] > u_[k - 1])) throw InputError("cooling table: u(T) not increasing near log T = " + std::to_string(logT_[k]));
  alpha_.assign(n, 0.5);  // above the table: free-free, Lambda ~ T^1/2
  for (size_t k = 0; k + 1 < n; ++k) alpha_[k] = std::log(L_[k + 1] / L_[k]) / std::log(u_[k + 1] / u_[k]);
  // Time-evolution function at the nodes, integrated down from the top node.
  Y_.assign(n, 0.0);
  for (size_t k = n - 1; k-- > 0;) {
    const double a = alpha_[k];
    const double seg = std::fabs(a - 1) < 1e-12
                           ? u_[k] / L_[k] * std::log(u_[k + 1] / u_[k])
                           : std::pow(u_[k], a) / L_[k] * (std::pow(u_[k + 1], 1 - a) - std::pow(u_[k], 1 - a)) / (1 - a);
    Y_[k] = Y_[k + 1] + seg;
  }
}

double CoolingTable::interpolate_in_log_T(const std::vector<double>& y, double T) const {
  const double lT = std::log10(T);
  if (lT <= logT_.front()) return y.front();
  if (lT >= logT_.back()) return y.back();
  const size_t k = static_cast<size_t>(std::upper_bound(logT_.begin(), logT_.end(), lT) - logT_.begin()) - 1;
  const double f = (lT - logT_[k]) / (logT_[k + 1] - logT_[k]);
  return y[k] + f * (y[k + 1] - y[k]);
}

double CoolingTable::mean_molecular_weight(double T) const { return interpolate_in_log_T(mu_, T); }

double CoolingTable::electron_fraction(double T) const {
  // Below the table the gas is taken as neutral: no free electrons, no Compton coupling.
  return T < T_.front() ? 0.0 : interpolate_in_log_T(xe_, T);
}

double CoolingTable::compton_relax(double u, double dt, double redshift) const {
  // du/dt = -C x_e (T - T_cmb), C = 5.65e-36 (1+z)^4 X / m_H [erg s^-1 g^-1 K^-1] (GADGET's
  // form of the KWH96 term, docs/physics.md#cooling). With x_e and u/T held at their start values the
  // step is an exact exponential relaxation towards the CMB temperature: stable for any dt.
  const double T = temperature(u);
  const double xe = electron_fraction(T);
  if (!(T > 0) || xe <= 0) return u;
  const double zp1 = 1 + redshift;
  const double C = 5.65e-36 * zp1 * zp1 * zp1 * zp1 * X_ / kHydrogenMass;
  const double kappa = u / T;  // u per kelvin at the current ionisation state
  const double u_cmb = kappa * 2.7255 * zp1;
  return u_cmb + (u - u_cmb) * std::exp(-C * xe / kappa * dt);
}

double CoolingTable::internal_energy(double T) const {
  return constants::boltzmann_erg_K * T / ((gamma_ - 1) * mean_molecular_weight(T) * constants::proton_mass_g);
}

double CoolingTable::temperature(double u) const {
  if (!(u > 0)) return 0;
  // Outside the table mu is constant and T ~ u.
  if (u <= u_.front()) return T_.front() * u / u_.front();
  if (u >= u_.back()) return T_.back() * u / u_.back();
  // On node k's segment mu is linear in x = log10 T, so
  //   g(x) = ln u_k + (x - x_k) ln 10 - ln(mu(x) / mu_k) - ln u
  // is smooth, and Newton's method from the secant in ln u reaches rounding in a few steps
  // (bisection needed 60, each with a pow and a log). A step that leaves the bracket bisects it.
  const size_t k = segment(u);
  const double x0 = logT_[k], dx = logT_[k + 1] - x0, dmu = (mu_[k + 1] - mu_[k]) / dx;
  const double target = std::log(u), ln_u0 = ln_u_[k];
  double lo = x0, hi = logT_[k + 1];
  double x = x0 + dx * (target - ln_u0) / (ln_u_[k + 1] - ln_u0);
  for (int it = 0; it < 50; ++it) {
    const double mu = mu_[k] + (x - x0) * dmu;
    const double g = ln_u0 + (x - x0) * kLn10 - std::log(mu / mu_[k]) - target;
    (g < 0 ? lo : hi) = x;
    const double next = x - g / (kLn10 - dmu / mu);
    const double stepped = next > lo && next < hi ? next : 0.5 * (lo + hi);
    const double tolerance = 1e-15 * (1 + std::fabs(x));
    const bool converged = std::fabs(stepped - x) <= tolerance || hi - lo <= tolerance;
    x = stepped;
    if (converged) break;
  }
  return std::pow(10.0, x);
}

size_t CoolingTable::segment(double u) const {
  if (u <= u_.front()) return 0;
  if (u >= u_.back()) return u_.size() - 1;
  return static_cast<size_t>(std::upper_bound(u_.begin(), u_.end(), u) - u_.begin()) - 1;
}

double CoolingTable::lambda_of_u(double u) const {
  if (u < u_.front()) return 0;  // no CIE data below the table: no cooling
  const size_t k = segment(u);
  return L_[k] * std::pow(u / u_[k], alpha_[k]);
}

double CoolingTable::lambda(double T) const { return lambda_of_u(internal_energy(T)); }

double CoolingTable::cooling_rate(double u, double rho) const {
  const double nH = X_ * rho / kHydrogenMass;
  return -nH * nH * lambda_of_u(u) / rho;
}

double CoolingTable::cooling_time(double u, double rho) const {
  const double r = cooling_rate(u, rho);
  return r < 0 ? -u / r : HUGE_VAL;
}

double CoolingTable::tef(double u) const {
  const size_t k = segment(u);
  const double a = alpha_[k];
  if (u >= u_.back()) {  // above the table, Lambda = L_top (u/u_top)^a: Y < 0
    return -std::pow(u_.back(), a) / L_.back() * (std::pow(u, 1 - a) - std::pow(u_.back(), 1 - a)) / (1 - a);
  }
  if (std::fabs(a - 1) < 1e-12) return Y_[k + 1] + u_[k] / L_[k] * std::log(u_[k + 1] / u);
  return Y_[k + 1] + std::pow(u_[k], a) / L_[k] * (std::pow(u_[k + 1], 1 - a) - std::pow(u, 1 - a)) / (1 - a);
}

double CoolingTable::tef_inverse(double y) const {
  if (y >= Y_.front()) return u_.front();  // cooled to the bottom of the table
  if (y <= Y_.back()) {                    // still above the table
    const double a = alpha_.back();
    const double w = std::pow(u_.back(), 1 - a) - (1 - a) * L_.back() / std::pow(u_.back(), a) * y;
    return std::pow(w, 1 / (1 - a));
  }
  // Y decreases with u: find k with Y_[k+1] <= y < Y_[k].
  size_t lo = 0, hi = Y_.size() - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (Y_[mid] > y ? lo : hi) = mid;
  }
  const size_t k = lo;
  const double a = alpha_[k];
  if (std::fabs(a - 1) < 1e-12) return u_[k + 1] * std::exp(-(L_[k] / u_[k]) * (y - Y_[k + 1]));
  const double w = std::pow(u_[k + 1], 1 - a) - (1 - a) * L_[k] / std::pow(u_[k], a) * (y - Y_[k + 1]);
  return std::clamp(std::pow(w, 1 / (1 - a)), u_[k], u_[k + 1]);
}

double CoolingTable::integrate(double u, double rho, double dt, double dudt_external, double u_floor,
                               double compton_redshift) const {
  const double nH = X_ * rho / kHydrogenMass;
  const double C = nH * nH / rho;  // du/dt = -C Lambda(u)
  double v = std::max(u + 0.5 * dt * dudt_external, u_floor);
  if (v > u_.front()) v = tef_inverse(tef(v) + C * dt);  // exact; stops at the bottom of the table
  if (compton_redshift >= 0) v = std::max(compton_relax(v, dt, compton_redshift), u_floor);
  v = std::max(v + 0.5 * dt * dudt_external, u_floor);
  return std::isfinite(v) ? v : u_floor;
}

double CoolingTable::integrate_internal(const CgsPerInternal& cgs, double u, double rho, double dt, double dudt_external,
                                       double u_floor, double compton_redshift) const {
  const double v = integrate(u * cgs.specific_energy, rho * cgs.density, dt * cgs.time,
                             dudt_external * cgs.specific_energy / cgs.time, u_floor * cgs.specific_energy,
                             compton_redshift);
  return v / cgs.specific_energy;
}

}  // namespace protogal
