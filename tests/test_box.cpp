// Periodic boxes (issue 16; docs/physics.md#periodic-boxes): second-order Lagrangian
// displacements against closed forms, fixed and paired realisations, the Eisenstein & Hu
// transfer function, and box initial conditions whose measured P(k) is the input.
#include <gtest/gtest.h>

#include <cmath>

#include "box.hpp"
#include "cosmology.hpp"
#include "linear_field.hpp"
#include "mesh.hpp"
#include "power_spectrum.hpp"
#include "spectrum_params.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

constexpr int kGrid = 32;
constexpr double kBox = 100.0;  // Mpc/h

/// A density grid from f(x, y, z) at the cell positions x = j L / n.
template <class F>
std::vector<double> grid_of(F&& f) {
  std::vector<double> d(size_t(kGrid) * kGrid * kGrid);
  const double cell = kBox / kGrid;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int l = 0; l < kGrid; ++l) d[(size_t(i) * kGrid + j) * kGrid + l] = f(i * cell, j * cell, l * cell);
  return d;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

const PowerSpectrum& unit_spectrum() {
  static const PowerSpectrum P = PowerSpectrum::bbks(0.2, 1.0, 0.8);
  return P;
}

}  // namespace

TEST(SecondOrderLpt, VanishesForOnePlaneWave) {
  // One plane wave is one-dimensional, where the Zel'dovich approximation is exact: every
  // term of the second-order source phi_,ii phi_,jj - phi_,ij^2 (i != j) is zero.
  const double k = 2 * M_PI / kBox * 3;
  const auto d = grid_of([&](double x, double, double) { return 0.1 * std::cos(k * x); });
  const LinearField f(kGrid, kBox, unit_spectrum(), d);
  const auto s1 = f.displacement();
  const auto s2 = f.second_order_displacement();
  // s = -grad phi with lap phi = delta: s_x = -(0.1 / k) sin(k x), the others zero.
  const auto expected = grid_of([&](double x, double, double) { return -0.1 / k * std::sin(k * x); });
  double err = 0;
  for (size_t c = 0; c < expected.size(); ++c) err = std::max(err, std::fabs(s1[0][c] - expected[c]));
  EXPECT_LT(err, 1e-12 * 0.1 / k);
  for (int a = 0; a < 3; ++a) EXPECT_LT(max_abs(s2[a]), 1e-14 * 0.1 / k) << "axis " << a;
}

TEST(SecondOrderLpt, TwoCrossedPlaneWavesMatchTheClosedForm) {
  // phi = A cos(k1 x) + B cos(k2 y) (lap phi = delta): the source is phi_,xx phi_,yy =
  // A B k1^2 k2^2 cos(k1 x) cos(k2 y), so phi2 = -A B k1^2 k2^2 cos cos / (k1^2 + k2^2).
  const double k1 = 2 * M_PI / kBox * 2, k2 = 2 * M_PI / kBox * 5, A = 30, B = 4;
  const auto d = grid_of([&](double x, double y, double) {
    return -A * k1 * k1 * std::cos(k1 * x) - B * k2 * k2 * std::cos(k2 * y);
  });
  const LinearField f(kGrid, kBox, unit_spectrum(), d);
  const auto s2 = f.second_order_displacement();
  const double c = -A * B * k1 * k1 * k2 * k2 / (k1 * k1 + k2 * k2);
  const auto gx = grid_of([&](double x, double y, double) { return -c * k1 * std::sin(k1 * x) * std::cos(k2 * y); });
  const auto gy = grid_of([&](double x, double y, double) { return -c * k2 * std::cos(k1 * x) * std::sin(k2 * y); });
  double ex = 0, ey = 0;
  for (size_t i = 0; i < gx.size(); ++i) {
    ex = std::max(ex, std::fabs(s2[0][i] - gx[i]));
    ey = std::max(ey, std::fabs(s2[1][i] - gy[i]));
  }
  const double scale = std::fabs(c) * k2;
  EXPECT_LT(ex, 1e-12 * scale);
  EXPECT_LT(ey, 1e-12 * scale);
  EXPECT_LT(max_abs(s2[2]), 1e-12 * scale);
  EXPECT_GT(max_abs(gx), 0.1 * scale);  // the check is not of a vanishing field
}

TEST(SecondOrderLpt, ShiftedDisplacementIsTheFieldHalfACellAway) {
  // The gas lattice's displacements come from a phase shift: for a wave the grid resolves,
  // exactly the wave at the moved points.
  const double k = 2 * M_PI / kBox * 4, cell = kBox / kGrid;
  const auto d = grid_of([&](double, double y, double) { return 0.05 * std::cos(k * y); });
  const LinearField f(kGrid, kBox, unit_spectrum(), d);
  const auto s = f.displacement(Vec3(0.5, 0.5, 0.5) * cell);
  const auto expected = grid_of([&](double, double y, double) { return -0.05 / k * std::sin(k * (y + 0.5 * cell)); });
  double err = 0;
  for (size_t i = 0; i < expected.size(); ++i) err = std::max(err, std::fabs(s[1][i] - expected[i]));
  EXPECT_LT(err, 1e-12 * 0.05 / k);
}

TEST(LinearFieldRealisation, FixedAmplitudesArePowerAndPairsAreOpposite) {
  const PowerSpectrum& P = unit_spectrum();
  const LinearField fixed(kGrid, kBox, P, 7, {.fixed_amplitude = true});
  for (const auto& b : fixed.measure_power(8)) {
    if (b.modes > 0) {
      EXPECT_REL_NEAR(b.measured, b.expected, 1e-12) << "k = " << b.k;
    }
  }
  const LinearField paired(kGrid, kBox, P, 7, {.fixed_amplitude = true, .inverted = true});
  const auto a = fixed.density(), b = paired.density();
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], -b[i]);
  // A Gaussian draw of the same seed has the same phases, and scatters about P.
  const LinearField gaussian(kGrid, kBox, P, 7);
  double worst = 0;
  for (const auto& bin : gaussian.measure_power(8))
    if (bin.modes > 20) worst = std::max(worst, std::fabs(bin.measured / bin.expected - 1) * std::sqrt(bin.modes));
  EXPECT_GT(worst, 0.05);  // not fixed: the scatter is there
  EXPECT_LT(worst, 4.0);   // and within 4 sigma of the mode count
}

TEST(EisensteinHu, NoWiggleShapeAndAcousticOscillations) {
  // Omega_m = 0.3, Omega_b = 0.045, h = 0.7: both fits tend to 1 at large scales; the full
  // fit oscillates about the no-wiggle shape with the period 2 pi / s of the sound horizon
  // s (eq. 6; about 105 Mpc/h, 150 Mpc, for these parameters), by a few per cent. The
  // no-wiggle fit's own s (eq. 26) is within 2% of eq. 6, as the paper states.
  const EisensteinHu full(0.3, 0.045, 0.7, true), smooth(0.3, 0.045, 0.7, false);
  EXPECT_NEAR(full(1e-5), 1.0, 1e-3);
  EXPECT_NEAR(smooth(1e-5), 1.0, 1e-3);
  const double s = full.sound_horizon();
  EXPECT_REL_NEAR(s / 0.7, 150.0, 0.03);
  EXPECT_REL_NEAR(smooth.sound_horizon(), s, 0.02);
  std::vector<double> peaks;
  double prev2 = 0, prev1 = 0, kprev = 0;
  double worst = 0;
  for (double k = 0.05; k < 0.4; k += 1e-4) {  // the first peak, at 0.076, and those after
    const double r = full(k) / smooth(k);
    worst = std::max(worst, std::fabs(r - 1));
    if (k > 0.0502 && prev1 > prev2 && prev1 > r) peaks.push_back(kprev);
    prev2 = prev1;
    prev1 = r;
    kprev = k;
  }
  EXPECT_LT(worst, 0.15);
  EXPECT_GT(worst, 0.01);
  ASSERT_GE(peaks.size(), 4u);
  for (size_t i = 1; i < 4; ++i) EXPECT_REL_NEAR(peaks[i] - peaks[i - 1], 2 * M_PI / s, 0.03) << "peak " << i;
}

namespace {

/// The TSC mesh of the measurements: four cells per particle spacing, where the aliased
/// images (the interlacing cancels the odd ones) stay below 0.3% of P for k < k_Nyquist / 2
/// of the particles. A CIC mesh of 128 (two cells a spacing) leaves +-1% in single bins.
constexpr int kMesh = 256;

/// The input power D^2 P(k) averaged over a mesh bin's modes (bins of width 2 pi / L, bin b
/// holding |m| in [b + 0.5, b + 1.5)) up to a quarter of the mesh's frequencies, (Mpc/h)^3.
std::vector<double> expected_bin_power(const PowerSpectrum& P, double D, double L, int n) {
  std::vector<double> sum(n / 2, 0), count(n / 2, 0);
  for (int i = -n / 4; i <= n / 4; ++i)
    for (int j = -n / 4; j <= n / 4; ++j)
      for (int l = -n / 4; l <= n / 4; ++l) {
        const double m = std::sqrt(double(i * i + j * j + l * l));
        const int b = int(std::floor(m + 0.5)) - 1;
        if (b < 0 || b >= n / 2) continue;
        sum[b] += D * D * P(2 * M_PI / L * m);
        count[b] += 1;
      }
  for (int b = 0; b < n / 2; ++b) sum[b] = count[b] > 0 ? sum[b] / count[b] : 0;
  return sum;
}

struct BoxPower {
  std::vector<PowerEstimate> measured;
  std::vector<double> expected;
};

/// A dark-matter box of 64^3 particles in 200 Mpc/h at z = 49, measured on the kMesh^3 TSC
/// mesh in kpc/h (the file's units) and converted to Mpc/h.
BoxPower box_power(const std::vector<std::string>& overrides) {
  Parameters prm;
  box_declare_params(prm);
  prm.set("Box", "N", "64");
  prm.set("Box", "size", "200");
  for (size_t i = 0; i + 1 < overrides.size(); i += 2) prm.set("Box", overrides[i], overrides[i + 1]);
  prm.resolve();
  const Snapshot s = box_make(prm);
  BoxPower out;
  out.measured = particle_power(s.particles, {}, s.header.box_size, kMesh, MeshAssignment::tsc, 2, 1, false);
  for (auto& e : out.measured) {
    e.k *= 1e3;
    e.power *= 1e-9;
  }
  const Cosmology c = cosmology_from_params(prm, "Box");
  const double D = Background(c, 0.1).growth(1 / (1 + prm.real("Box", "z_start")));
  // The mesh's bins are in its own units: bin b of a 128 mesh on the 200 Mpc/h box.
  out.expected = expected_bin_power(spectrum_from_params(prm, "Box"), D, 200, kMesh);
  return out;
}

}  // namespace

TEST(BoxInitialConditions, FixedAmplitudePowerIsTheInput) {
  // Without cosmic variance the particles' P(k) must be the input D^2 P(k) for k below half
  // the particle Nyquist frequency (pi N / 2 L = 0.50 h/Mpc), far inside the mode-count
  // errors of a Gaussian draw (3-30% per bin). Measured: at most 0.72% (k = 0.32 h/Mpc) at
  // z = 49, and 0.3% for the same field at z = 500, the estimator's remaining aliasing.
  const BoxPower b = box_power({"fixed_amplitude", "true"});
  const double k_half_nyquist = M_PI * 64 / 200 / 2;
  int checked = 0;
  for (size_t i = 0; i < b.measured.size(); ++i) {
    const auto& e = b.measured[i];
    if (e.k > k_half_nyquist) break;
    EXPECT_REL_NEAR(e.power, b.expected[i], 0.01) << "k = " << e.k << " h/Mpc";
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

TEST(BoxInitialConditions, GaussianPowerIsTheInputWithinCosmicVariance) {
  // A Gaussian realisation scatters about the input by 1/sqrt(modes) per bin: every bin below
  // half the particle Nyquist frequency within 4 sigma, and the chi^2 per bin near 1.
  for (const std::string order : {"2"}) {
    const BoxPower b = box_power({"lpt_order", order});
    const double k_half_nyquist = M_PI * 64 / 200 / 2;
    double chi2 = 0;
    int bins = 0;
    for (size_t i = 0; i < b.measured.size(); ++i) {
      const auto& e = b.measured[i];
      if (e.k > k_half_nyquist) break;
      const double sigma = b.expected[i] / std::sqrt(double(e.modes));
      EXPECT_LT(std::fabs(e.power - b.expected[i]), 4 * sigma) << "k = " << e.k << " h/Mpc, order " << order;
      chi2 += std::pow((e.power - b.expected[i]) / sigma, 2);
      ++bins;
    }
    EXPECT_LT(chi2 / bins, 2.0) << "order " << order;
    EXPECT_GT(chi2 / bins, 0.2) << "order " << order;
  }
}
