#include "massfunction.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "snapshot.hpp"
#include "spectrum_params.hpp"
#include "units.hpp"

namespace protogal {

namespace {

constexpr double kDeltaCollapse = 1.686;  // linear overdensity of spherical collapse

}  // namespace

double mass_function_multiplicity(MassFunctionFit fit, double sigma) {
  if (fit == MassFunctionFit::warren) {
    // Warren et al. 2006, ApJ 646, 881, eq. 5 with their best fit.
    const double A = 0.7234, a = 1.625, b = 0.2538, c = 1.1982;
    return A * (std::pow(sigma, -a) + b) * std::exp(-c / (sigma * sigma));
  }
  // Sheth & Tormen 1999, MNRAS 308, 119, eq. 10 (A normalises the mass in halos to 1).
  const double A = 0.3222, a = 0.707, p = 0.3;
  const double nu = kDeltaCollapse / sigma;
  return A * std::sqrt(2 * a / M_PI) * (1 + std::pow(1 / (a * nu * nu), p)) * nu * std::exp(-0.5 * a * nu * nu);
}

double mean_matter_density(const Cosmology& c) {
  // rho_crit = 3 H0^2 / (8 pi G) with H0 = 100 km/s/Mpc: (Msun/h) / (Mpc/h)^3.
  const double H0 = 1e7 / constants::Mpc_cm;  // s^-1
  const double rho_crit = 3 * H0 * H0 / (8 * M_PI * constants::G_cgs) * std::pow(constants::Mpc_cm, 3) /
                          constants::solar_mass_g;
  return c.omega0 * rho_crit;
}

HaloMassFunction::HaloMassFunction(PowerSpectrum spectrum, const Cosmology& cosmology)
    : spectrum_(std::move(spectrum)), background_(cosmology, 1.0), rho_mean_(mean_matter_density(cosmology)) {}

double HaloMassFunction::radius(double M) const { return std::cbrt(3 * M / (4 * M_PI * rho_mean_)); }

double HaloMassFunction::sigma(double M, double a) const {
  return spectrum_.sigma(radius(M)) * (a == 1 ? 1.0 : background_.growth(a));
}

double HaloMassFunction::slope(double M) const {
  // Central difference in ln M; sigma's quadrature is good to 1e-10, so the step's
  // truncation error (eps^2 ~ 1e-4 of the curvature) dominates and stays below 1e-5.
  const double eps = 0.01;
  return (std::log(sigma(M * std::exp(-eps))) - std::log(sigma(M * std::exp(eps)))) / (2 * eps);
}

double HaloMassFunction::dn_dlnM(MassFunctionFit fit, double M, double a) const {
  return mass_function_multiplicity(fit, sigma(M, a)) * rho_mean_ / M * slope(M);
}

double HaloMassFunction::bin_mean(MassFunctionFit fit, double M_lo, double M_hi, double a) const {
  // Simpson's rule on 8 intervals in ln M: the function is smooth over a bin.
  const int n = 8;
  const double l0 = std::log(M_lo), dl = (std::log(M_hi) - l0) / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * dn_dlnM(fit, std::exp(l0 + i * dl), a);
  }
  return s * dl / 3 / (n * dl);
}

HaloCatalogue read_halo_catalogue(const std::string& path) {
  h5::Handle f = h5::open_file(path);
  h5::Handle hd = h5::open_group(f.get(), "Header", path);
  const std::string where = "'" + path + "' /Header";
  if (!h5::attr_exists(hd.get(), "Ngroups_Total"))
    throw InputError(where + ": no Ngroups_Total: not a group catalogue (fof_tab) file");
  const SnapshotHeader h = read_hdf5_header(path);
  HaloCatalogue cat;
  cat.source = path;
  if (!(h.box_size > 0))
    throw InputError("'" + path + "': Header/BoxSize is 0: a mass function needs the volume of a periodic box");
  if (!h.has_cosmology)
    throw InputError("'" + path + "': no cosmology (Omega0, HubbleParam in /Header or /Parameters)");
  const PhysicalScale scale = physical_scale(h);
  // physical_scale gives physical kpc and Msun; the table is comoving Mpc/h and Msun/h.
  cat.box = h.box_size * scale.kpc / scale.a * scale.h / 1000;
  cat.redshift = h.redshift;
  cat.cosmology = h.cosmology;
  const int64_t n = h5::read_attr_int(hd.get(), "Ngroups_Total", where);
  if (h5::attr_exists(hd.get(), "NumFiles") && h5::read_attr_int(hd.get(), "NumFiles", where) != 1)
    throw InputError(where + ": a catalogue split over several files; pass a single-file catalogue");
  if (n < 0) throw InputError(where + ": Ngroups_Total is negative");
  if (n == 0) return cat;
  h5::Handle g = h5::open_group(f.get(), "Group", path);
  const std::string w = "'" + path + "' /Group";
  cat.mass = h5::read_doubles(g.get(), "GroupMass", size_t(n), 1, w);
  cat.length = h5::read_u64s(g.get(), "GroupLen", size_t(n), w);
  for (double& m : cat.mass) m *= scale.msun * scale.h;
  return cat;
}

void massfunction_declare_params(Parameters& p) {
  declare_cosmology_params(p, "MassFunction", {.omega0 = "0.3", .omega_lambda = "0.7", .omega_baryon = "0.045",
                                               .hubble = "0.7", .spectral_index = "0.96", .sigma8 = "0.8",
                                               .transfer = "eisenstein-hu"});
  p.declare({.section = "MassFunction", .key = "min_particles", .type = ParamType::integer, .default_value = "100",
             .doc = "smallest halo counted, in particles", .min = 1.0});
  p.declare({.section = "MassFunction", .key = "bins_per_decade", .type = ParamType::real, .default_value = "4",
             .doc = "bins in log10 M per decade", .min = 0.5, .max = 100.0});
  p.declare({.section = "MassFunction", .key = "warren_correction", .type = ParamType::boolean,
             .default_value = "true",
             .doc = "correct FoF masses for discreteness, N -> N (1 - N^-0.6) (Warren et al. 2006, eq. 2), as their "
                    "fit was calibrated"});
}

CsvTable mass_function_table(const Parameters& prm, const HaloCatalogue& cat) {
  const Cosmology c = cosmology_from_params(prm, "MassFunction");
  for (auto [name, mine, theirs] : {std::tuple{"Omega0", c.omega0, cat.cosmology.omega0},
                                    std::tuple{"HubbleParam", c.hubble_param, cat.cosmology.hubble_param}})
    if (std::fabs(mine - theirs) > 1e-6 * std::max(1.0, std::fabs(theirs)))
      throw InputError(log::format("MassFunction:%s is %g but '%s' has %g: give the cosmology of the run", name, mine,
                                   cat.source.c_str(), theirs));
  const HaloMassFunction fits(spectrum_from_params(prm, "MassFunction"), c);
  const auto min_len = uint64_t(prm.integer("MassFunction", "min_particles"));
  const bool correct = prm.boolean("MassFunction", "warren_correction");
  std::vector<double> M;
  for (size_t i = 0; i < cat.mass.size(); ++i) {
    if (cat.length[i] < min_len) continue;
    M.push_back(correct ? cat.mass[i] * (1 - std::pow(double(cat.length[i]), -0.6)) : cat.mass[i]);
  }
  const double a = 1 / (1 + cat.redshift), volume = std::pow(cat.box, 3);
  CsvTable t;
  t.comments = {log::format("halo mass function of %s: %zu halos of >= %llu particles, z = %g, box %.6g Mpc/h%s",
                            cat.source.c_str(), M.size(), (unsigned long long)min_len, cat.redshift, cat.box,
                            correct ? ", masses corrected N(1 - N^-0.6)" : ""),
                "M_lo, M_hi, M_mean in Msun/h; dn_dlnM, its Poisson error and the fits' bin means in (h/Mpc)^3; "
                "sigma the linear rms at M_mean and z; warren: Warren et al. 2006, sheth_tormen: Sheth & Tormen 1999"};
  t.columns = {"M_lo", "M_hi", "M_mean", "N", "dn_dlnM", "dn_dlnM_err", "sigma", "warren", "sheth_tormen",
               "ratio_warren", "ratio_sheth_tormen"};
  if (M.empty()) return t;
  // Bins from the lightest halo counted, so the first one is complete.
  const double per_decade = prm.real("MassFunction", "bins_per_decade");
  const auto [lo_it, hi_it] = std::minmax_element(M.begin(), M.end());
  const double l0 = std::log10(*lo_it) - 1e-9;
  const int nbins = std::max(1, int(std::ceil((std::log10(*hi_it) - l0) * per_decade + 1e-9)));
  std::vector<double> count(nbins, 0), msum(nbins, 0);
  for (double m : M) {
    const int b = std::clamp(int((std::log10(m) - l0) * per_decade), 0, nbins - 1);
    count[b] += 1;
    msum[b] += m;
  }
  // All halos above the lightest against each fit's integral to 1000 times the heaviest.
  const double lo_all = std::pow(10, l0), hi_all = 1000 * *hi_it;
  auto expected = [&](MassFunctionFit fit) {
    // The integrand falls exponentially at the top: integrate in pieces of a decade.
    double n = 0;
    for (double m = lo_all; m < hi_all; m *= 10)
      n += fits.bin_mean(fit, m, std::min(10 * m, hi_all), a) * std::log(std::min(10.0, hi_all / m));
    return n * volume;
  };
  const double n_w = expected(MassFunctionFit::warren), n_st = expected(MassFunctionFit::sheth_tormen);
  t.comments.push_back(log::format("all %zu halos against the fits' numbers above the lightest: Warren %.1f (ratio "
                                   "%.3f), Sheth-Tormen %.1f (ratio %.3f); Poisson error of the count %.3f",
                                   M.size(), n_w, double(M.size()) / n_w, n_st, double(M.size()) / n_st,
                                   1 / std::sqrt(double(M.size()))));
  for (int b = 0; b < nbins; ++b) {
    if (count[b] == 0) continue;
    const double lo = std::pow(10, l0 + b / per_decade), hi = std::pow(10, l0 + (b + 1) / per_decade);
    const double dlnM = std::log(hi / lo), mean = msum[b] / count[b];
    const double measured = count[b] / volume / dlnM, err = std::sqrt(count[b]) / volume / dlnM;
    const double w = fits.bin_mean(MassFunctionFit::warren, lo, hi, a);
    const double st = fits.bin_mean(MassFunctionFit::sheth_tormen, lo, hi, a);
    t.rows.push_back({lo, hi, mean, count[b], measured, err, fits.sigma(mean, a), w, st, measured / w, measured / st});
  }
  return t;
}

}  // namespace protogal
