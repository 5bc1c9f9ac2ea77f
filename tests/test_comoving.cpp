// Comoving integration (issue 5 section 2-3): an isolated sphere in an expanding
// Einstein-de Sitter background with vacuum boundaries. A uniform sphere stays at rest in
// comoving coordinates, a small plane-wave Zel'dovich perturbation grows as D(a), a
// uniform adiabatic gas cools as a^-2, the Layzer-Irvine equation holds on a CDM sphere,
// outputs land on the listed redshifts, and a restart ends bit-identical.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cdm.hpp"
#include "cooling_table.hpp"
#include "csv.hpp"
#include "placement.hpp"
#include "sim_fixture.hpp"
#include "snapshot.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

std::string fresh_dir(const std::string& name) { return protogal_test::fresh_test_dir("comoving", name); }

/// The EdS sphere of docs/physics.md#cdm-proto-galaxy (h = 0.5, R = 1.46 Mpc = 730 kpc/h) on a lattice of n
/// particles of one type, at z = 30, with a plane-wave Zel'dovich displacement of amplitude
/// `amp` (kpc/h, comoving) and wavelength `wavelength` along x, and gas temperature T.
struct UniformSphere {
  double R = 730, a = 1.0 / 31, amp = 0, wavelength = 365, T = 1e4;
  Vec3 offset = Vec3::Zero();  ///< where the sphere's centre lies (comoving kpc/h)
  size_t n = 4000;
  int type = type_dm;
  std::vector<Vec3> q;

  std::string write(const std::string& path) {
    Snapshot s;
    s.header.comoving = s.header.has_cosmology = true;
    s.header.cosmology = Cosmology{1.0, 0.0, 0.0, 0.5};
    s.header.time = a;
    s.header.redshift = 1 / a - 1;
    s.header.units.G = s.header.units.G_from_units();
    const Background bg(s.header.cosmology, hubble_100_internal(s.header.units));
    q = place_lattice_sphere(n, R, 0.5);
    ParticleStore& p = s.particles;
    p.resize(n, type == type_gas ? n : 0);
    const double m = bg.mean_matter_density(s.header.units.G) * 4 * M_PI / 3 * R * R * R / double(n);
    const double k = 2 * M_PI / wavelength, H = bg.hubble(a);
    for (size_t i = 0; i < n; ++i) {
      p.type[i] = uint8_t(type);
      p.softening_class[i] = uint8_t(type);
      p.id[i] = i + 1;
      p.mass[i] = m;
      const Vec3 disp(amp * std::sin(k * q[i][0]), 0, 0);
      p.pos[i] = offset + q[i] + disp;
      p.vel[i] = a * H * disp / std::sqrt(a);  // u = a H f D s with f = 1, stored as u / sqrt(a)
      if (type == type_gas) {
        p.internal_energy[i] = CoolingTable::primordial().internal_energy(T) / 1e10;
        p.smoothing_length[i] = 0.5 * std::cbrt(3 * 64.0 / (4 * M_PI * n)) * R;
      }
    }
    write_snapshot(path, s, nullptr, false);
    return path;
  }
};

Parameters comoving_params(const std::string& ics, const std::string& out, double a_end,
                           std::vector<std::pair<std::string, std::string>> extra) {
  extra.insert(extra.begin(), {{"Units:GravityConstantInternal", "0"}, {"TimeIntegration:max_step", "0.02"}});
  return protogal_test::test_run_params(ics, out, a_end, extra);
}

}  // namespace

TEST(Comoving, UniformSphereStaysAndAPlaneWaveGrowsAsTheGrowthFactor) {
  // The same lattice sphere of 8000 dark-matter particles, once unperturbed and once with a
  // plane wave; both run from z = 30, with an output at z = 5 and the end at z = 0.
  const std::string dir = fresh_dir("growth");
  {
    std::ofstream list(dir + "/outputs.txt");
    list << "5\n";
  }
  UniformSphere flat, wave;
  flat.n = wave.n = 8000;
  wave.amp = 0.02 * wave.wavelength / (2 * M_PI);  // delta = k A = 0.02 at z = 30, 0.1 at z = 5
  const std::string ics_flat = flat.write(dir + "/flat.hdf5"), ics_wave = wave.write(dir + "/wave.hdf5");
  for (const auto& [ics, out] : {std::pair{ics_flat, dir + "/flat"}, std::pair{ics_wave, dir + "/wave"}})
    ASSERT_EQ(protogal_test::run_simulation(comoving_params(
                  ics, out, 1.0, {{"Gravity:softening_type1", "10"}, {"Output:output_list", dir + "/outputs.txt"}})),
              0);
  const Snapshot flat0 = read_snapshot(ics_flat), flat5 = read_snapshot(dir + "/flat/snap_0001.hdf5"),
                 flat_end = read_snapshot(dir + "/flat/snap_0002.hdf5");
  EXPECT_REL_NEAR(flat_end.header.time, 1.0, 1e-12);
  EXPECT_NEAR(flat5.header.redshift, 5.0, 1e-9);
  // Unperturbed: the 50% and 80% Lagrangian radii (comoving) stay within 1% from z = 30 to 0.
  // (The outermost lattice shell sees less interior mass than the continuum it stands for,
  // so the last few per cent of the mass drift outwards; that edge is not tested here.)
  auto lagrangian = [](const ParticleStore& p, double f) {
    std::vector<double> r;
    for (const auto& x : p.pos) r.push_back(x.norm());
    std::sort(r.begin(), r.end());
    return r[size_t(f * double(r.size()))];
  };
  for (double f : {0.5, 0.8}) EXPECT_REL_NEAR(lagrangian(flat_end.particles, f), lagrangian(flat0.particles, f), 0.01) << f;
  // Perturbed: the wave's amplitude, projected on sin(k q_x) over particles within R/2 and
  // measured against the unperturbed run (which takes out the lattice's own motion), grows
  // by D(z=5)/D(z=30) = 31/6 in EdS.
  const Snapshot wave0 = read_snapshot(ics_wave), wave5 = read_snapshot(dir + "/wave/snap_0001.hdf5");
  auto amplitude = [&](const Snapshot& w, const Snapshot& f) {
    const double k = 2 * M_PI / wave.wavelength;
    std::vector<double> fx(f.particles.size());
    for (size_t i = 0; i < f.particles.size(); ++i) fx[f.particles.id[i] - 1] = f.particles.pos[i][0];
    double num = 0, den = 0;
    for (size_t i = 0; i < w.particles.size(); ++i) {
      const Vec3& q = wave.q[w.particles.id[i] - 1];
      if (q.norm() > 0.5 * wave.R) continue;
      num += (w.particles.pos[i][0] - fx[w.particles.id[i] - 1]) * std::sin(k * q[0]);
      den += std::sin(k * q[0]) * std::sin(k * q[0]);
    }
    return num / den;
  };
  EXPECT_REL_NEAR(amplitude(wave5, flat5) / amplitude(wave0, flat0), 31.0 / 6.0, 0.03) << "EdS: D = a";
}

TEST(Comoving, UniformAdiabaticGasCoolsAsInverseSquareScaleFactor) {
  const std::string dir = fresh_dir("adiabatic");
  UniformSphere u;
  u.type = type_gas;
  u.n = 4000;
  const std::string ics = u.write(dir + "/ics.hdf5");
  const double a_end = 1.0 / 6;
  ASSERT_EQ(protogal_test::run_simulation(comoving_params(ics, dir + "/out", a_end, {{"Gravity:softening_type0", "10"}})), 0);
  const Snapshot end = read_snapshot(dir + "/out/snap_0001.hdf5");
  const Snapshot start = read_snapshot(ics);
  double u0 = 0, u1 = 0;
  size_t n = 0;
  for (size_t i = 0; i < end.particles.size(); ++i) {
    if (u.q[end.particles.id[i] - 1].norm() > 0.5 * u.R) continue;
    u1 += end.particles.internal_energy[i];
    u0 += start.particles.internal_energy[end.particles.id[i] - 1];
    ++n;
  }
  ASSERT_GT(n, 100u);
  EXPECT_REL_NEAR(u1 / u0, std::pow(a_end / u.a, -2), 0.01);
}

TEST(Comoving, AnOffCentreSphereKeepsItsMomentumAndCentre) {
  // A perturbed sphere whose centre of mass lies 200 kpc/h (0.27 R) from the origin. The
  // vacuum-boundary term is taken about the centre of mass, so it adds no net force: the
  // momentum changes only by the tree's own force errors, and the centre stays put. (About
  // the origin the term would push the sphere: Delta p = (Omega0 H0^2 / 2) M x_cm int dt/a.)
  const std::string dir = fresh_dir("off_centre");
  UniformSphere s;
  s.amp = 0.05 * s.wavelength / (2 * M_PI);
  s.offset = Vec3(200, -50, 30);
  const std::string ics = s.write(dir + "/ics.hdf5");
  ASSERT_EQ(protogal_test::run_simulation(comoving_params(ics, dir + "/out", 1.0 / 6, {{"Gravity:softening_type1", "10"}})),
            0);
  const CsvTable t = read_csv(dir + "/out/energy.csv");
  const auto px = t.values("p_x"), py = t.values("p_y"), pz = t.values("p_z");
  const auto xc = t.values("x_cm"), yc = t.values("y_cm"), zc = t.values("z_cm");
  const Snapshot end = read_snapshot(dir + "/out/snap_0001.hdf5");
  double scale = 0;  // sum m |w| at the end, w = a^2 dx/dt = a^1.5 times the file's velocity
  for (size_t i = 0; i < end.particles.size(); ++i)
    scale += end.particles.mass[i] * end.particles.vel[i].norm() * std::pow(end.header.time, 1.5);
  double dp = 0, dx = 0;
  for (size_t r = 0; r < px.size(); ++r) {
    dp = std::max(dp, Vec3(px[r] - px[0], py[r] - py[0], pz[r] - pz[0]).norm());
    dx = std::max(dx, Vec3(xc[r] - xc[0], yc[r] - yc[0], zc[r] - zc[0]).norm());
  }
  // Measured: |dp| / sum m|w| = 4.3e-5 and the centre moves 0.004 kpc/h; with the term about
  // the origin, 1.0 and 119 kpc/h.
  EXPECT_LT(dp / scale, 1e-4);
  EXPECT_LT(dx, 1e-3 * s.R);
  EXPECT_GT(Vec3(xc[0], yc[0], zc[0]).norm(), 150.0) << "the sphere is off-centre";
}

TEST(Comoving, LayzerIrvineOnACdmSphere) {
  // Dark matter and adiabatic gas from a constrained CDM sphere, z = 30 to 0, comoving
  // softening: E_kin + E_pot + E_th + int (2 E_kin + E_pot + 3 (gamma-1) E_th) dln a stays
  // constant. Bound: 1% of the largest |E_pot| (0.2% and 0.4% measured, DM and DM + gas).
  const std::string dir = fresh_dir("layzer_irvine");
  const Parameters prm = protogal_test::cdm_params({{"N_gas", "500"}, {"N_dm", "1000"}, {"grid", "32"}});
  write_snapshot(dir + "/ics.hdf5", cdm_make(prm), nullptr, false);
  ASSERT_EQ(protogal_test::run_simulation(comoving_params(dir + "/ics.hdf5", dir + "/out", 1.0,
                                                          {{"Gravity:softening_type0", "30"},
                                                           {"Gravity:softening_type1", "40"}})),
            0);
  const CsvTable t = read_csv(dir + "/out/energy.csv");
  const auto E = t.values("E_tot"), LI = t.values("E_LI"), W = t.values("E_pot"), z = t.values("z");
  double wmax = 0, worst = 0;
  for (double w : W) wmax = std::max(wmax, std::fabs(w));
  for (size_t r = 0; r < E.size(); ++r) worst = std::max(worst, std::fabs(E[r] + LI[r] - E[0] - LI[0]));
  EXPECT_LT(worst / wmax, 0.01);
  EXPECT_NEAR(z.front(), 30.0, 1e-9);
  EXPECT_NEAR(z.back(), 0.0, 1e-12);
}

TEST(Comoving, OutputsOnListedRedshiftsAndRestartIsBitIdentical) {
  const std::string dir = fresh_dir("restart");
  const Parameters prm = protogal_test::cdm_params({{"N_gas", "300"}, {"N_dm", "300"}, {"grid", "32"}});
  write_snapshot(dir + "/ics.hdf5", cdm_make(prm), nullptr, false);
  {
    std::ofstream list(dir + "/outputs.txt");
    list << "# redshifts\n20\n12.5\n";
  }
  auto run = [&](const std::string& sub, int stop, bool resume) {
    return protogal_test::run_simulation(
        comoving_params(dir + "/ics.hdf5", dir + "/" + sub, 0.125,
                        {{"Gravity:softening_type0", "31"}, {"Gravity:softening_type1", "77.5"},
                         {"Gravity:softening_max_physical_type0", "1"}, {"Gravity:softening_max_physical_type1", "2.5"},
                         {"Cooling:model", "primordial"}, {"Output:output_list", dir + "/outputs.txt"},
                         {"Restart:stop_after_steps", std::to_string(stop)}}),
        resume);
  };
  ASSERT_EQ(run("a", 0, false), 0);
  ASSERT_EQ(run("b", 40, false), 3);
  ASSERT_EQ(run("b", 0, true), 0);
  const double expected_z[] = {30, 20, 12.5, 7};
  for (int k = 0; k < 4; ++k) {
    const Snapshot s = read_snapshot(dir + "/a/snap_000" + std::to_string(k) + ".hdf5");
    EXPECT_NEAR(s.header.redshift, expected_z[k], 1e-9 * expected_z[k]) << "snapshot " << k;
    EXPECT_REL_NEAR(s.header.time, 1 / (1 + expected_z[k]), 1e-12);
  }
  const Snapshot a = read_snapshot(dir + "/a/snap_0003.hdf5"), b = read_snapshot(dir + "/b/snap_0003.hdf5");
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.pos[i], b.particles.pos[i]) << "particle " << i;
    ASSERT_EQ(a.particles.vel[i], b.particles.vel[i]) << "particle " << i;
  }
  for (size_t i = 0; i < a.particles.count(type_gas); ++i)
    ASSERT_EQ(a.particles.internal_energy[i], b.particles.internal_energy[i]) << "gas particle " << i;
  const CsvTable sa = read_csv(dir + "/a/energy.csv"), sb = read_csv(dir + "/b/energy.csv");
  ASSERT_EQ(sa.rows.size(), sb.rows.size());
  const auto la = sa.values("E_LI"), lb = sb.values("E_LI");
  for (size_t r = 0; r < la.size(); ++r) ASSERT_EQ(la[r], lb[r]) << "row " << r;
}
