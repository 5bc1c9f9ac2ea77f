// Cooling: the KWH96 primordial function against docs/physics.md#cooling's cross-check table, the
// Sutherland & Dopita reader at its nodes, and the exact isochoric integrator against a
// converged GSL ODE solution for steps from 0.01 to 100 cooling times.
#include <gtest/gtest.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cooling/cooling.hpp"
#include "data_files.hpp"
#include "test_util.hpp"

using namespace protogal;

TEST(Cooling, PrimordialMatchesCrossCheckTable) {
  // docs/physics.md#cooling, column "KWH X = 0.76": log(Lambda/n_H^2) and n_e/n_H.
  struct Row {
    double logT, logL, ne;
  };
  const Row rows[] = {{4.0, -26.30, 0.001}, {4.1, -23.76, 0.039}, {4.2, -22.12, 0.41}, {4.25, -21.83, 0.70},
                      {4.3, -21.80, 0.87},  {4.5, -22.20, 1.04},  {4.9, -22.22, 1.11}, {5.0, -22.27, 1.14},
                      {6.0, -23.25, 1.16},  {7.0, -23.01, 1.16},  {8.0, -22.60, 1.16}};
  const double y = 0.24 / (4 * 0.76);
  const CoolingTable table = CoolingTable::primordial(0.76);
  for (const Row& r : rows) {
    const double T = std::pow(10.0, r.logT);
    EXPECT_NEAR(std::log10(kwh_cooling_rate(T, y)), r.logL, 0.02) << "log T = " << r.logT;
    EXPECT_NEAR(std::log10(table.lambda(T)), r.logL, 0.02) << "table, log T = " << r.logT;
    const double ne = kwh_abundances(T, y).n_e;
    if (r.ne < 0.01) EXPECT_NEAR(ne, r.ne, 0.0006) << "log T = " << r.logT;  // quoted to one digit
    else EXPECT_NEAR(std::log10(ne), std::log10(r.ne), 0.02) << "log T = " << r.logT;
  }
  // mu: nearly neutral at 10^4 K, (1 + 4y)/(1 + y) = 1.22, and fully ionised (1 + 4y)/(2 + 3y)
  // = 0.588 for X = 0.76.
  EXPECT_REL_NEAR(table.mean_molecular_weight(1e4), (1 + 4 * y) / (1 + y), 2e-3);
  EXPECT_REL_NEAR(table.mean_molecular_weight(1e7), (1 + 4 * y) / (2 + 3 * y), 1e-3);
}

TEST(Cooling, SutherlandDopitaTablesReturnTheirNodes) {
  const std::string dir = std::string(PROTOGAL_DATA_DIR) + "/sd93";
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".cie") continue;
    ++files;
    const CoolingTable t = CoolingTable::sutherland_dopita(e.path().string());
    EXPECT_GE(t.log_T().size(), 89u) << e.path();
    for (size_t k = 0; k < t.log_T().size(); ++k)
      EXPECT_NEAR(std::log10(t.lambda(std::pow(10.0, t.log_T()[k]))), t.log_lambda()[k], 1e-9)
          << e.path() << " log T = " << t.log_T()[k];
    EXPECT_GT(t.hydrogen_fraction(), 0.6) << e.path();  // metals lower X: 0.67 at [Fe/H] = +0.5
    EXPECT_LT(t.hydrogen_fraction(), 0.8) << e.path();
    EXPECT_EQ(t.lambda(0.5 * t.T_min()), 0.0);  // no CIE data below the table: no cooling
  }
  EXPECT_EQ(files, 8);
  // m-10 (the paper's 0.1 solar): log Lambda_net = -21.36 at the metal peak, 10^5.35 K (docs/physics.md#cooling).
  // rho24 = 2.114 for mzero (docs/physics.md#cooling): X = m_H / (rho24 1e-24 g) = 0.792.
  EXPECT_NEAR(CoolingTable::sutherland_dopita(dir + "/mzero.cie").hydrogen_fraction(), 0.792, 0.001);
  const CoolingTable m10 = CoolingTable::sutherland_dopita(dir + "/m-10.cie");
  EXPECT_NEAR(std::log10(m10.lambda(std::pow(10.0, 5.35))), -21.36, 0.005);
  EXPECT_NEAR(m10.mean_molecular_weight(1e4), 1.19, 0.01);
}

TEST(Cooling, TemperatureInvertsInternalEnergyToRounding) {
  // T(u) solves u(T) = u on the node's segment (docs/physics.md#cooling): every table, from
  // below its first node to above its last, inside segments and on the nodes themselves.
  std::vector<CoolingTable> tables{CoolingTable::primordial(0.76)};
  for (const char* name : {"mzero", "m-10", "m+05"})
    tables.push_back(CoolingTable::sutherland_dopita(std::string(PROTOGAL_DATA_DIR) + "/sd93/" + name + ".cie"));
  for (const CoolingTable& t : tables) {
    std::vector<double> logT;
    for (double x = 3.0; x <= 9.0; x += 0.0037) logT.push_back(x);
    logT.insert(logT.end(), t.log_T().begin(), t.log_T().end());
    double worst = 0, last_T = 0;
    std::sort(logT.begin(), logT.end());
    for (double x : logT) {
      const double T = std::pow(10.0, x), u = t.internal_energy(T), back = t.temperature(u);
      worst = std::max(worst, std::fabs(back / T - 1));
      EXPECT_GE(back, last_T) << "log T = " << x;  // increasing with u
      last_T = back;
    }
    EXPECT_LT(worst, 1e-13);
  }
}

namespace {

struct OdeCtx {
  const CoolingTable* t;
  double rho;
};

/// Time for isochoric cooling from u0 to u1 by a converged ODE integration (rk8pd, 1e-12).
double ode_cooling_time(const CoolingTable& t, double rho, double u0, double u1) {
  OdeCtx ctx{&t, rho};
  gsl_odeiv2_system sys{[](double, const double y[], double f[], void* p) -> int {
                          const auto* c = static_cast<OdeCtx*>(p);
                          f[0] = c->t->cooling_rate(y[0], c->rho);
                          return GSL_SUCCESS;
                        },
                        nullptr, 1, &ctx};
  const double tc = t.cooling_time(u0, rho);
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6 * tc, 1e-12, 1e-12);
  double time = 0, y[1] = {u0};
  double dt = 1e-3 * tc;
  while (true) {
    double ts = time, ys = y[0];
    gsl_odeiv2_driver_apply(d, &time, time + dt, y);
    if (y[0] <= u1) {  // bisect the crossing inside the last interval
      double lo = ts, hi = time;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        double tm = ts, ym[1] = {ys};
        gsl_odeiv2_driver_reset(d);
        gsl_odeiv2_driver_apply(d, &tm, mid, ym);
        (ym[0] > u1 ? lo : hi) = mid;
      }
      gsl_odeiv2_driver_free(d);
      return 0.5 * (lo + hi);
    }
    dt = std::min(2 * dt, 0.05 * t.cooling_time(y[0], rho) + 1e-3 * tc);
  }
}

}  // namespace

TEST(Cooling, IsochoricCoolingTimeForAnyStep) {
  const CoolingTable table = CoolingTable::primordial(0.76);
  const double rho = 1e-24;  // g cm^-3
  const double u0 = table.internal_energy(1e7), u1 = table.internal_energy(2e4);
  const double t_ode = ode_cooling_time(table, rho, u0, u1);
  const double tc = table.cooling_time(u0, rho);
  for (double f : {0.01, 0.1, 1.0, 10.0, 100.0}) {
    const double dt = f * tc;
    double u = u0, time = 0;
    int steps = 0;
    while (true) {
      const double next = table.integrate(u, rho, dt, 0.0, 0.0);
      ASSERT_TRUE(std::isfinite(next));
      if (next <= u1) {  // the crossing inside this step: bisect on the sub-step length
        double lo = 0, hi = dt;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          (table.integrate(u, rho, mid, 0.0, 0.0) > u1 ? lo : hi) = mid;
        }
        time += 0.5 * (lo + hi);
        break;
      }
      u = next;
      time += dt;
      ASSERT_LT(++steps, 1000000);
    }
    EXPECT_REL_NEAR(time, t_ode, 0.01) << "step = " << f << " cooling times";
  }
}

TEST(Cooling, NeverNaNNeverBelowFloor) {
  const CoolingTable table = CoolingTable::primordial(0.76);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  const double u_floor = table.internal_energy(1e4);
  for (int k = 0; k < 20000; ++k) {
    const double u = std::pow(10.0, 10 + 8 * gsl_rng_uniform(rng));
    const double rho = std::pow(10.0, -30 + 10 * gsl_rng_uniform(rng));
    const double dt = std::pow(10.0, 8 + 10 * gsl_rng_uniform(rng));
    const double heat = (gsl_rng_uniform(rng) - 0.7) * u / dt * 10;
    const double v = table.integrate(u, rho, dt, heat, u_floor);
    ASSERT_TRUE(std::isfinite(v)) << "u " << u << " rho " << rho << " dt " << dt << " heat " << heat;
    ASSERT_GE(v, u_floor);
  }
  gsl_rng_free(rng);
}

#include "csv.hpp"
#include "log.hpp"
#include "sim_fixture.hpp"
#include "simulation.hpp"

TEST(Cooling, SimulatorRadiatesWhatTheTableSays) {
  // A 16^3 lattice of hot gas (n_H = 1 cm^-3, T = 10^6 K, kpc spacing, GADGET units), no
  // gravity, cooled for 0.5 Myr (a fifth of the initial cooling time u/|du/dt|). The interior
  // stays at constant density (the surface rarefaction moves ~0.1 kpc), so its temperature must follow the
  // table's isochoric solution; and E_kin + E_th + E_rad must stay constant.
  namespace fs = std::filesystem;
  const fs::path dir = protogal_test::fresh_test_dir("cooling", "run");
  const UnitSystem units;  // kpc/h, 1e10 Msun/h, km/s
  const CoolingTable table = CoolingTable::primordial(0.76);
  const double rho_cgs = 1.0 * 1.6735575e-24 / 0.76;
  const double rho = rho_cgs / units.density_g_per_cm3();
  const double u0 = table.internal_energy(1e6) / units.specific_energy_cgs();
  const int n = 16;
  Snapshot ic;
  ic.particles.resize(n * n * n, n * n * n);
  for (int i = 0, k = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l, ++k) {
        auto& p = ic.particles;
        p.type[k] = type_gas;
        p.id[k] = k + 1;
        p.mass[k] = rho;  // (1 kpc)^3 per particle
        p.pos[k] = Vec3(i + 0.5, j + 0.5, l + 0.5);
        p.internal_energy[k] = u0;
      }
  ic.header.units = units;
  ic.header.units.G = units.G_from_units();
  const std::string ics = (dir / "ics.hdf5").string();
  write_snapshot(ics, ic, nullptr, false);
  const double t_end = 0.5e6 * constants::year_s / units.time_s();
  // Physical units (GADGET's defaults): the Units section is left to the initial conditions.
  Parameters prm = protogal_test::test_run_params(
      ics, (dir / "out").string(), t_end,
      {{"Gravity:enabled", "false"}, {"Cooling:model", "primordial"},
       {"TimeIntegration:max_step", std::to_string(t_end / 16)}});
  prm.set("Units", "GravityConstantInternal", std::to_string(units.G_from_units()));
  prm.resolve();
  ASSERT_EQ(protogal_test::run_simulation(prm), 0);
  const Snapshot end = read_snapshot((dir / "out" / "snap_0001.hdf5").string());
  const double t_s = end.header.time * units.time_s();
  const double u_expected = table.integrate(table.internal_energy(1e6), rho_cgs, t_s, 0.0, 0.0);
  const double T_expected = table.temperature(u_expected);
  EXPECT_LT(T_expected, 9e5);  // it did cool (measured 8.1e5)
  EXPECT_GT(T_expected, 1.1e4);  // ... but not to the bottom of the table, where the test would be blind
  int inner = 0;
  for (size_t i = 0; i < end.particles.size(); ++i) {
    const Vec3 d = end.particles.pos[i] - Vec3(8, 8, 8);
    if (d.cwiseAbs().maxCoeff() > 3) continue;
    ++inner;
    EXPECT_REL_NEAR(end.particles.density[i], rho, 0.02) << "particle " << i;
    const double T = table.temperature(end.particles.internal_energy[i] * units.specific_energy_cgs());
    EXPECT_REL_NEAR(T, T_expected, 0.02) << "particle " << i;
  }
  EXPECT_GT(inner, 100);
  const CsvTable stats = read_csv((dir / "out" / "energy.csv").string());
  const auto K = stats.values("E_kin"), U = stats.values("E_th"), R = stats.values("E_rad");
  const double E0 = K[0] + U[0] + R[0];
  for (size_t r = 0; r < K.size(); ++r) EXPECT_NEAR(K[r] + U[r] + R[r], E0, 2e-3 * E0) << "row " << r;
  EXPECT_GT(R.back(), 0.1 * U[0]);  // a good part of the heat was radiated
}

TEST(Cooling, ComptonRelaxationMatchesTheAnalyticSolution) {
  // Fully ionised primordial gas (x_e = n_e/n_H and mu constant above ~1e5 K) at so low a
  // density that collisional cooling is negligible: du/dt = -C x_e (T - T_cmb) relaxes T
  // exponentially to T_cmb with tau = u / (C x_e T), C = 5.65e-36 (1+z)^4 X / m_H.
  const CoolingTable t = CoolingTable::primordial(0.76);
  const double z = 10, T0 = 1e8, T_cmb = 2.7255 * (1 + z);
  const double xe = t.electron_fraction(T0);
  EXPECT_REL_NEAR(xe, 1 + 2 * 0.24 / (4 * 0.76), 1e-6);  // n_e/n_H = 1 + 2y, y = n_He/n_H
  const double u0 = t.internal_energy(T0), kappa = u0 / T0;
  const double C = 5.65e-36 * std::pow(1 + z, 4) * 0.76 / 1.6735575e-24;
  const double tau = kappa / (C * xe);
  const double rho = 1e-32;  // g/cm^3: collisional losses ~1e-8 of Compton's here
  for (double step : {0.1, 1.0, 3.0}) {
    double u = u0;
    for (int k = 0; k < int(std::lround(3.0 / step)); ++k) u = t.integrate(u, rho, step * tau, 0.0, 0.0, z);
    const double T_exact = T_cmb + (T0 - T_cmb) * std::exp(-3.0);
    EXPECT_REL_NEAR(t.temperature(u), T_exact, 1e-3) << "step " << step << " tau";
  }
  // Without a redshift (non-comoving runs) there is no Compton term.
  EXPECT_REL_NEAR(t.integrate(u0, rho, tau, 0.0, 0.0), u0, 1e-6);
  // SD93 tables give x_e from their n_e and n_H columns (m-10, log T = 4.15: 0.2529 / 1.000).
  const std::string m10 = resolve_data_file("m-10", kCoolingTables, "test");
  EXPECT_REL_NEAR(CoolingTable::sutherland_dopita(m10).electron_fraction(std::pow(10.0, 4.15)), 0.2529, 1e-9);
}
