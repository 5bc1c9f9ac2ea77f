// The cosmological background, the power spectrum and its normalisation, the Gaussian
// field and its Hoffman-Ribak constraint, and the CDM sphere's Zel'dovich initial
// conditions (docs/physics.md#cdm-proto-galaxy; issue 5's IC tests).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numeric>

#include "cdm.hpp"
#include "error.hpp"
#include "gravity_direct.hpp"
#include "cosmology.hpp"
#include "linear_field.hpp"
#include "placement.hpp"
#include "power_spectrum.hpp"
#include "sim_fixture.hpp"
#include "softening.hpp"
#include "spin.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

Cosmology scdm() { return {1.0, 0.0, 0.1, 0.5}; }
Cosmology lcdm() { return {0.3, 0.7, 0.045, 0.7}; }

}  // namespace

TEST(Background, EinsteinDeSitterClosedForms) {
  const Background bg(scdm(), 0.1);
  for (double a : {1.0 / 31, 0.1, 0.5, 1.0}) {
    EXPECT_REL_NEAR(bg.E(a), std::pow(a, -1.5), 1e-14);
    EXPECT_REL_NEAR(bg.growth(a), a, 1e-9);
    EXPECT_REL_NEAR(bg.growth_rate(a), 1.0, 1e-9);
    EXPECT_REL_NEAR(bg.cosmic_time(a), 2.0 / 3.0 * std::pow(a, 1.5) / 0.1, 1e-9);
  }
  // Drift and kick factors over the whole run and over one short step.
  for (auto [a0, a1] : {std::pair{1.0 / 31, 1.0}, std::pair{0.2, 0.2 * std::exp(0.01)}}) {
    const double l0 = std::log(a0), l1 = std::log(a1);
    EXPECT_REL_NEAR(bg.drift_factor(l0, l1), 2 * (std::pow(a0, -0.5) - std::pow(a1, -0.5)) / 0.1, 1e-10);
    EXPECT_REL_NEAR(bg.gravity_kick_factor(l0, l1), 2 * (std::sqrt(a1) - std::sqrt(a0)) / 0.1, 1e-10);
    EXPECT_REL_NEAR(bg.hydro_kick_factor(l0, l1), 2.0 / 3.0 * (std::pow(a1, 1.5) - std::pow(a0, 1.5)) / 0.1, 1e-10);
    EXPECT_REL_NEAR(bg.drift_factor(l1, l0), -bg.drift_factor(l0, l1), 1e-15);
  }
}

TEST(Background, LambdaCdmGrowthMatchesTheOde) {
  // d^2D/dlna^2 + (2 + dlnH/dlna) dD/dlna = 3/2 Omega_m(a) D, integrated with GSL from
  // deep in matter domination (D = a there), against the Heath integral.
  const Background bg(lcdm(), 0.1);
  const Cosmology c = lcdm();
  struct Ctx {
    const Background* bg;
    Cosmology c;
  } ctx{&bg, c};
  auto rhs = [](double lna, const double y[], double dy[], void* p) -> int {
    const auto* x = static_cast<const Ctx*>(p);
    const double a = std::exp(lna), E2 = std::pow(x->bg->E(a), 2);
    const double om = x->c.omega0 / (a * a * a) / E2;
    const double dlnH = -1.5 * om - (1 - x->c.omega0 - x->c.omega_lambda) / (a * a) / E2;
    dy[0] = y[1];
    dy[1] = -(2 + dlnH) * y[1] + 1.5 * om * y[0];
    return GSL_SUCCESS;
  };
  gsl_odeiv2_system sys{+rhs, nullptr, 2, &ctx};
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-12, 0);
  const double a_init = 1e-4;
  double t = std::log(a_init), y[2] = {a_init, a_init};
  std::vector<std::pair<double, double>> samples;
  for (double a : {0.1, 0.5, 1.0}) {
    ASSERT_EQ(gsl_odeiv2_driver_apply(d, &t, std::log(a), y), GSL_SUCCESS);
    samples.push_back({y[0], y[1] / y[0]});
  }
  gsl_odeiv2_driver_free(d);
  const double D1 = samples.back().first;
  const double as[3] = {0.1, 0.5, 1.0};
  for (int k = 0; k < 3; ++k) {
    EXPECT_REL_NEAR(bg.growth(as[k]), samples[k].first / D1, 1e-5) << "a = " << as[k];
    EXPECT_REL_NEAR(bg.growth_rate(as[k]), samples[k].second, 1e-5) << "a = " << as[k];
  }
  // The well-known suppression D(1) / a_early for Omega_m = 0.3 flat: 0.779 (Carroll, Press & Turner 1992).
  EXPECT_NEAR(1.0 / (bg.growth(1e-3) / 1e-3), 0.779, 0.003);
}

TEST(PowerSpectrum, Sigma8NormalisationByIndependentQuadrature) {
  const PowerSpectrum P = PowerSpectrum::bbks(0.25, 1.0, 0.7);
  // Composite Simpson in ln k with 2e5 intervals, independent of the GSL routine used inside.
  auto sigma = [&](double R) {
    const int n = 200000;
    const double lo = std::log(1e-5), hi = std::log(2e3 / R), dx = (hi - lo) / n;
    double s = 0;
    for (int i = 0; i <= n; ++i) {
      const double k = std::exp(lo + i * dx), w = top_hat_window(k * R);
      const double f = P(k) * w * w * k * k * k;
      s += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    return std::sqrt(s * dx / 3 / (2 * M_PI * M_PI));
  };
  EXPECT_REL_NEAR(sigma(8.0), 0.7, 1e-4);
  EXPECT_REL_NEAR(P.sigma(8.0), 0.7, 1e-10);
  EXPECT_REL_NEAR(P.sigma(1.0), sigma(1.0), 1e-4);
  // BBKS itself: T -> 1 at small k, and the published q = 1 value.
  EXPECT_REL_NEAR(bbks_transfer(1e-6, 0.5), 1.0, 1e-4);
  EXPECT_REL_NEAR(bbks_transfer(0.5, 0.5),
                  std::log(3.34) / 2.34 * std::pow(1 + 3.89 + 16.1 * 16.1 + std::pow(5.46, 3) + std::pow(6.71, 4), -0.25),
                  1e-12);
}

TEST(PowerSpectrum, TabulatedTransferReproducesBbks) {
  const std::string dir = protogal_test::fresh_test_dir("cosmology", "transfer_table");
  const std::string path = dir + "/tk.txt";
  {
    std::ofstream out(path);
    out << "# k [h/Mpc]  T(k) (scaled by 3: the reader normalises)\n";
    for (double lk = -5; lk <= 3.0001; lk += 0.02) out << std::pow(10, lk) << " " << 3 * bbks_transfer(std::pow(10, lk), 0.5) << "\n";
  }
  const PowerSpectrum a = PowerSpectrum::bbks(0.5, 1.0, 0.7);
  const PowerSpectrum b = PowerSpectrum::tabulated(TransferTable(path), 1.0, 0.7);
  for (double k : {0.01, 0.1, 1.0, 10.0}) EXPECT_REL_NEAR(b(k), a(k), 1e-3) << "k = " << k;
  EXPECT_THROW(TransferTable(dir + "/missing.txt"), InputError);
}

TEST(LinearField, MeasuredPowerWithinCosmicVariance) {
  const PowerSpectrum P = PowerSpectrum::bbks(0.5, 1.0, 0.7);
  const LinearField f(64, 20.0, P, 7);
  int tested = 0;
  for (const auto& b : f.measure_power(10)) {
    if (b.modes < 10) continue;
    // Each |d_k|^2 is exponentially distributed: the bin mean has relative rms 1/sqrt(modes).
    // Bound: 4 standard deviations.
    EXPECT_LT(std::fabs(b.measured / b.expected - 1), 4 / std::sqrt(double(b.modes)))
        << "k = " << b.k << " h/Mpc, " << b.modes << " modes";
    ++tested;
  }
  EXPECT_GE(tested, 8);
  // The real-space variance equals the sum over the modes (Parseval, an FFT normalisation check).
  const auto d = f.density();
  double var = 0;
  for (double x : d) var += x * x;
  var /= double(d.size());
  EXPECT_REL_NEAR(var, f.variance(), 1e-10);
  // ... and the realisation's variance is the spectrum's within its cosmic variance (a few per cent here).
  EXPECT_REL_NEAR(var, f.filtered_variance(0.0), 0.05);
}

TEST(LinearField, ConstraintAndZeldovichDisplacement) {
  const PowerSpectrum P = PowerSpectrum::bbks(0.5, 1.0, 0.7);
  LinearField f(48, 6.0, P, 3);
  const double R = 0.73, target = 3 * P.sigma(R);
  f.constrain_filtered_value(R, target);
  // Measured on the real-space smoothed field at the origin cell: a different path through FFTW.
  EXPECT_REL_NEAR(f.filtered_density(R)[0], target, 1e-6);
  EXPECT_REL_NEAR(f.filtered_at_origin(R), target, 1e-12);
  // div s = -delta, checked mode by mode with transforms of our own: i k . s_k = -d_k for
  // every mode off the Nyquist planes (where the derivative is set to zero).
  const auto s = f.displacement();
  const auto d = f.density();
  const int n = f.n();
  auto forward = [&](const std::vector<double>& x) {
    std::vector<double> in(x);
    std::vector<std::complex<double>> out(size_t(n) * n * (n / 2 + 1));
    fftw_plan plan = fftw_plan_dft_r2c_3d(n, n, n, in.data(), reinterpret_cast<fftw_complex*>(out.data()), FFTW_ESTIMATE);
    fftw_execute(plan);
    fftw_destroy_plan(plan);
    return out;
  };
  const auto S0 = forward(s[0]), S1 = forward(s[1]), S2 = forward(s[2]), D = forward(d);
  auto kw = [&](int i) { return 2 * M_PI / f.box() * (i <= n / 2 ? i : i - n); };
  double err = 0, norm = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n / 2; ++l) {
        if (i == n / 2 || j == n / 2) continue;
        const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
        const std::complex<double> I(0, 1);
        const std::complex<double> div = I * (kw(i) * S0[idx] + kw(j) * S1[idx] + kw(l) * S2[idx]);
        err += std::norm(div + D[idx]);
        norm += std::norm(D[idx]);
      }
  EXPECT_LT(std::sqrt(err / norm), 1e-10);
}

TEST(CdmSphere, ZeldovichVelocitiesMassAndSpin) {
  const Parameters prm = protogal_test::cdm_params({{"N_gas", "1000"}, {"N_dm", "1000"}, {"grid", "48"}, {"lambda", "0"}});
  CdmReport rep;
  const Snapshot s = cdm_make(prm, rep);
  const ParticleStore& p = s.particles;
  const double a = s.header.time;
  EXPECT_REL_NEAR(a, 1.0 / 31, 1e-14);
  EXPECT_REL_NEAR(rep.filtered_after, 3 * rep.sigma_filter, 1e-10);
  // EdS: D = a, f = 1, H = H0 a^-3/2 with H0 = 0.1 km/s per kpc/h.
  EXPECT_REL_NEAR(rep.growth, a, 1e-9);
  EXPECT_REL_NEAR(rep.hubble, hubble_100_internal(s.header.units) * std::pow(a, -1.5), 1e-12);
  // Velocities: u = a H f D s exactly, with D s = x - q and GADGET's v / sqrt(a) on file,
  // q the lattices moved as a whole so that the centre of mass lies on the origin.
  const auto qg = place_lattice_sphere(1000, rep.radius, 0.5), qd = place_lattice_sphere(1000, rep.radius, 0.0);
  Vec3 lattice_centre = Vec3::Zero();
  for (size_t i = 0; i < p.size(); ++i) lattice_centre += p.mass[i] * (i < 1000 ? qg[i] : qd[i - 1000]);
  lattice_centre /= p.total_mass();
  EXPECT_GT(lattice_centre.norm(), 1e-3 * rep.radius) << "the lattices alone are off-centre: the shift is tested";
  EXPECT_LT(p.centre_of_mass().norm(), 1e-14 * rep.radius);
  double worst = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3 q = (i < 1000 ? qg[i] : qd[i - 1000]) - lattice_centre;
    const Vec3 expected = a * rep.hubble * rep.growth_rate * (p.pos[i] - q);
    worst = std::max(worst, (p.vel[i] * std::sqrt(a) - expected).norm() / expected.norm());
  }
  EXPECT_LT(worst, 1e-9);
  // Mass: the mean matter density for h = 0.5 is 6.94e10 Msun/Mpc^3 (docs/physics.md#cdm-proto-galaxy), so the
  // 1.46 Mpc sphere holds 9.0e11 Msun; the lattice's cells add up to that volume exactly, and
  // the outermost lattice point lies within one spacing of R.
  const double h = 0.5, msun = s.header.units.mass_g / constants::solar_mass_g / h;
  EXPECT_REL_NEAR(rep.mean_density * msun * std::pow(1e3 * h, 3), 6.94e10, 2e-3);
  EXPECT_REL_NEAR(p.total_mass(), rep.mean_density * 4 * M_PI / 3 * std::pow(rep.radius, 3), 1e-12);
  EXPECT_REL_NEAR(p.total_mass() * msun, 9.0e11, 0.01);
  double qmax = 0;
  for (const auto& q : qd) qmax = std::max(qmax, q.norm());
  EXPECT_NEAR(qmax, rep.radius, std::cbrt(4 * M_PI / 3 / 1000) * rep.radius);
  double mg = 0;
  for (size_t i = 0; i < 1000; ++i) mg += p.mass[i];
  EXPECT_REL_NEAR(mg / p.total_mass(), 0.1, 1e-12);
  EXPECT_EQ(s.header.comoving, true);
  EXPECT_REL_NEAR(s.header.redshift, 30.0, 1e-14);
}

TEST(CdmSphere, RealisedSpinMatchesTheRequest) {
  const Parameters prm = protogal_test::cdm_params({{"N_gas", "1000"}, {"N_dm", "1000"}, {"grid", "48"}, {"lambda", "0.06"}});
  CdmReport rep;
  const Snapshot s = cdm_make(prm, rep);
  // Recompute lambda from the file's variables: physical r = a x, v = H r + sqrt(a) v_file.
  ParticleStore phys = s.particles;
  const double a = s.header.time;
  for (size_t i = 0; i < phys.size(); ++i) {
    phys.pos[i] = a * s.particles.pos[i];
    phys.vel[i] = rep.hubble * phys.pos[i] + std::sqrt(a) * s.particles.vel[i];
  }
  const double h = 0.5;
  EXPECT_REL_NEAR(spin_parameter(phys, s.header.units.G, 2 * h, 5 * h), 0.06, 0.01);
  EXPECT_GT(rep.omega, 0);
  // The spin is about the centre of mass, on the origin: no net momentum (to rounding).
  Vec3 momentum = Vec3::Zero();
  double scale = 0;
  for (size_t i = 0; i < s.particles.size(); ++i) {
    momentum += s.particles.mass[i] * s.particles.vel[i];
    scale += s.particles.mass[i] * s.particles.vel[i].norm();
  }
  EXPECT_LT(momentum.norm() / scale, 1e-14);
}

TEST(CdmSphere, LargeSpheresSpinThroughTheTree) {
  // Above 30000 particles the spin is measured with the tree (direct sums grow as N^2);
  // the realised lambda, summed here directly, must still be the one asked for.
  const Parameters prm =
      protogal_test::cdm_params({{"N_gas", "16000"}, {"N_dm", "16000"}, {"grid", "48"}, {"lambda", "0.06"}});
  CdmReport rep;
  const Snapshot s = cdm_make(prm, rep);
  const ParticleStore& q = s.particles;
  const size_t n = q.size();
  ASSERT_GT(n, 30000u);
  const double a = s.header.time, G = s.header.units.G, h = 0.5;
  std::vector<Vec3> r(n), v(n);
  std::vector<double> support(n);
  double M = 0;
  Vec3 com = Vec3::Zero(), vcom = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    r[i] = a * q.pos[i];
    v[i] = rep.hubble * r[i] + std::sqrt(a) * q.vel[i];
    support[i] = kSplineSupportPerPlummer * (q.type[i] == type_gas ? 2 * h : 5 * h);
    M += q.mass[i];
    com += q.mass[i] * r[i];
    vcom += q.mass[i] * v[i];
  }
  com /= M;
  vcom /= M;
  std::vector<uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  std::vector<Vec3> acc;
  std::vector<double> pot;
  gravity_direct(r, q.mass, support, G, all, acc, pot);
  double E = 0;
  Vec3 J = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 dv = v[i] - vcom;
    J += q.mass[i] * (r[i] - com).cross(dv);
    E += q.mass[i] * (0.5 * dv.squaredNorm() + 0.5 * pot[i] + (q.type[i] == type_gas ? q.internal_energy[i] : 0.0));
  }
  const double lambda = J.norm() * std::sqrt(std::fabs(E)) / (G * std::pow(M, 2.5));
  EXPECT_REL_NEAR(lambda, 0.06, 1e-3);
}
