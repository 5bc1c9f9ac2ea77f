// Halo mass functions: sigma(M) against its sigma_8 normalisation, the Sheth-Tormen fit's
// mass normalisation, the binned table against a catalogue drawn from the Warren fit, and
// a catalogue written by protogal-fof read back in Msun/h and Mpc/h.
#include <gtest/gtest.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <cmath>

#include "error.hpp"
#include "fof_catalogue.hpp"
#include "massfunction.hpp"
#include "sim_fixture.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

Cosmology lcdm() {
  Cosmology c;
  c.omega0 = 0.3;
  c.omega_lambda = 0.7;
  c.omega_baryon = 0.045;
  c.hubble_param = 0.7;
  return c;
}

HaloMassFunction eh_mass_function() {
  return HaloMassFunction(PowerSpectrum::eisenstein_hu(EisensteinHu(0.3, 0.045, 0.7, true), 0.96, 0.8), lcdm());
}

}  // namespace

TEST(MassFunction, SigmaOfTheMassInEightMpcIsSigma8) {
  const HaloMassFunction mf = eh_mass_function();
  const double M8 = 4 * M_PI / 3 * std::pow(8.0, 3) * mf.mean_density();
  EXPECT_REL_NEAR(mf.radius(M8), 8.0, 1e-12);
  EXPECT_REL_NEAR(mf.sigma(M8), 0.8, 1e-8);
  // rho_crit = 2.775e11 h^2 Msun / Mpc^3
  // (to 3e-5: CODATA 2018 G and the IAU solar mass against older constants)
  EXPECT_REL_NEAR(mean_matter_density(lcdm()), 0.3 * 2.77536627e11, 1e-4);
  // sigma falls with mass, and the slope dln(1/sigma)/dlnM matches a wider difference.
  EXPECT_GT(mf.sigma(1e12), mf.sigma(1e14));
  const double s = mf.slope(1e13);
  const double wide = (std::log(mf.sigma(1e13 / 1.2)) - std::log(mf.sigma(1e13 * 1.2))) / (2 * std::log(1.2));
  EXPECT_REL_NEAR(s, wide, 2e-3);
  // Galaxy masses (R of 0.1 Mpc/h) reach the window's dense oscillations: still finite and
  // falling with mass.
  const double s_small = mf.sigma(1e8), s_mid = mf.sigma(1e10);
  EXPECT_TRUE(std::isfinite(s_small));
  EXPECT_GT(s_small, s_mid);
  EXPECT_GT(s_mid, mf.sigma(1e12));
  // Growth: sigma(M, a) = D(a) sigma(M) with D(1) = 1 (core/cosmology's growth factor).
  EXPECT_REL_NEAR(mf.sigma(1e13, 0.5) / mf.sigma(1e13), Background(lcdm(), 1.0).growth(0.5), 1e-12);
}

TEST(MassFunction, ShethTormenPutsAllMassInHalos) {
  // The fit's A = 0.3222 makes int f(sigma) dln(1/sigma) = 1 (Sheth & Tormen 1999, eq. 10).
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(1000);
  gsl_function F;
  F.function = [](double ln_inv_sigma, void*) {
    return mass_function_multiplicity(MassFunctionFit::sheth_tormen, std::exp(-ln_inv_sigma));
  };
  F.params = nullptr;
  double total = 0, err = 0;
  gsl_integration_qags(&F, std::log(1e-8), std::log(1e3), 0, 1e-10, 1000, ws, &total, &err);
  gsl_integration_workspace_free(ws);
  EXPECT_NEAR(total, 1.0, 2e-3);
  // Warren et al. 2006's fit at sigma = 1: A (1 + b) exp(-c).
  EXPECT_REL_NEAR(mass_function_multiplicity(MassFunctionFit::warren, 1.0), 0.7234 * 1.2538 * std::exp(-1.1982), 1e-12);
}

TEST(MassFunction, TableRecoversTheFitACatalogueWasDrawnFrom) {
  // Halos drawn as Poisson numbers in fine mass bins from the Warren fit in a (1 Gpc/h)^3
  // box: every table bin with more than 30 halos agrees with the fit within 4 Poisson sigma,
  // and the bins' counts add up to the catalogue.
  const HaloMassFunction mf = eh_mass_function();
  HaloCatalogue cat;
  cat.box = 1000;
  cat.cosmology = lcdm();
  cat.source = "drawn";
  const double m_particle = 1e11;
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 12);
  // From 10^13.25 to 10^15.25 in steps of 1/100 dex: the table's bins (4 per decade) are
  // filled edge to edge.
  const double dl = std::log(10.0) / 100;
  for (int step = 0; step < 200; ++step) {
    const double l = std::log(std::pow(10.0, 13.25)) + step * dl;
    const double mean = mf.dn_dlnM(MassFunctionFit::warren, std::exp(l + dl / 2)) * dl * std::pow(cat.box, 3);
    for (unsigned k = gsl_ran_poisson(rng, mean); k > 0; --k) {
      const double M = std::exp(l + dl * gsl_rng_uniform(rng));
      cat.mass.push_back(M);
      cat.length.push_back(uint64_t(M / m_particle));
    }
  }
  gsl_rng_free(rng);
  Parameters prm;
  massfunction_declare_params(prm);
  prm.set("MassFunction", "warren_correction", "false");
  prm.resolve();
  const CsvTable t = mass_function_table(prm, cat);
  double counted = 0;
  int tested = 0;
  for (const auto& row : t.rows) {
    const double n = row[t.column("N")];
    counted += n;
    if (n < 30) continue;
    ++tested;
    EXPECT_LT(std::fabs(row[t.column("ratio_warren")] - 1), 4 / std::sqrt(n)) << "bin at " << row[t.column("M_mean")];
    EXPECT_GT(row[t.column("ratio_warren")], 0);
  }
  EXPECT_EQ(counted, double(cat.mass.size()));
  EXPECT_GE(tested, 4);
}

TEST(MassFunction, ReadsACatalogueInMsunPerHAndMpcPerH) {
  // A 200-particle group of 1e10 Msun/h particles in a 100 Mpc/h box (GADGET units).
  Snapshot s;
  s.header.box_size = 1e5;
  s.header.has_cosmology = s.header.comoving = true;
  s.header.cosmology = lcdm();
  s.header.time = 1;
  ParticleStore& p = s.particles;
  p.resize(200, 0);
  FofCatalogue cat;
  FofGroup g;
  for (uint32_t i = 0; i < 200; ++i) {
    p.type[i] = type_dm;
    p.id[i] = i + 1;
    p.mass[i] = 1.0;
    p.pos[i] = Vec3(5e4, 5e4, 5e4 + i);
    g.members.push_back(i);
  }
  g.len = 200;
  g.mass = 200;
  g.len_type[type_dm] = 200;
  g.mass_type[type_dm] = 200;
  cat.groups.push_back(g);
  const std::string path = protogal_test::fresh_test_dir("massfunction", "read") + "/fof_tab_000.hdf5";
  write_fof_catalogue(path, s, cat);
  const HaloCatalogue h = read_halo_catalogue(path);
  ASSERT_EQ(h.mass.size(), 1u);
  EXPECT_REL_NEAR(h.mass[0], 2e12, 1e-3);  // GADGET's 1.989e43 g against the IAU solar mass
  EXPECT_EQ(h.length[0], 200u);
  EXPECT_REL_NEAR(h.box, 100.0, 1e-6);
  EXPECT_REL_NEAR(h.cosmology.hubble_param, 0.7, 1e-12);
  // Another cosmology than the catalogue's is refused by name.
  Parameters prm;
  massfunction_declare_params(prm);
  prm.set("MassFunction", "Omega0", "0.25");
  prm.resolve();
  try {
    mass_function_table(prm, h);
    ADD_FAILURE() << "a mismatched Omega0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MassFunction:Omega0"), std::string::npos) << e.what();
  }
}
