#include "spectrum_params.hpp"

#include "error.hpp"
#include "log.hpp"

namespace protogal {

void declare_cosmology_params(Parameters& p, const std::string& section, const CosmologyDefaults& d) {
  auto real = [&](const char* key, const char* def, const char* doc, std::optional<double> lo = {},
                  std::optional<double> hi = {}) {
    p.declare({.section = section, .key = key, .type = ParamType::real, .default_value = def, .doc = doc, .min = lo,
               .max = hi});
  };
  real("Omega0", d.omega0, "matter density parameter today", 1e-3, 10.0);
  real("OmegaLambda", d.omega_lambda, "cosmological constant today", -10.0, 10.0);
  real("OmegaBaryon", d.omega_baryon, "baryon density parameter; the gas mass fraction is OmegaBaryon / Omega0", 0.0,
       10.0);
  real("HubbleParam", d.hubble, "h = H0 / (100 km/s/Mpc)", 0.01, 10.0);
  real("spectral_index", d.spectral_index, "primordial spectral index n of P(k) = A k^n T(k)^2", -3.0, 5.0);
  real("sigma8", d.sigma8, "rms linear overdensity in 8 Mpc/h spheres at z = 0", 1e-6);
  p.declare({.section = section, .key = "transfer", .type = ParamType::string, .default_value = d.transfer,
             .doc = "transfer function: bbks (Bardeen et al. 1986, shape Gamma), eisenstein-hu (Eisenstein & Hu 1998 "
                    "with baryon oscillations), eisenstein-hu-nowiggle (its shape without them) or table (" +
                    section + ":transfer_table)",
             .choices = {"bbks", "eisenstein-hu", "eisenstein-hu-nowiggle", "table"}});
  real("shape_gamma", "0", "BBKS shape parameter Gamma (0: Omega0 h)", 0.0);
  p.declare({.section = section, .key = "transfer_table", .type = ParamType::string, .default_value = "",
             .doc = "text file of k [h/Mpc] and T(k) (e.g. CAMB or CLASS output), for transfer: table"});
  p.declare({.section = section, .key = "transfer_column", .type = ParamType::integer, .default_value = "2",
             .doc = "1-based column of T(k) in the transfer table (column 1 is k)", .min = 2.0, .max = 100.0});
}

Cosmology cosmology_from_params(const Parameters& p, const std::string& section) {
  Cosmology c;
  c.omega0 = p.real(section, "Omega0");
  c.omega_lambda = p.real(section, "OmegaLambda");
  c.omega_baryon = p.real(section, "OmegaBaryon");
  c.hubble_param = p.real(section, "HubbleParam");
  if (c.omega_baryon >= c.omega0)
    throw InputError(log::format("%s:OmegaBaryon (%g) must be below %s:Omega0 (%g)", section.c_str(), c.omega_baryon,
                                 section.c_str(), c.omega0));
  return c;
}

PowerSpectrum spectrum_from_params(const Parameters& p, const std::string& section) {
  const Cosmology c = cosmology_from_params(p, section);
  const double n_s = p.real(section, "spectral_index"), s8 = p.real(section, "sigma8");
  const std::string transfer = p.string(section, "transfer");
  if (transfer == "table")
    return PowerSpectrum::tabulated(
        TransferTable(p.string(section, "transfer_table"), int(p.integer(section, "transfer_column"))), n_s, s8);
  if (transfer == "eisenstein-hu" || transfer == "eisenstein-hu-nowiggle")
    return PowerSpectrum::eisenstein_hu(
        EisensteinHu(c.omega0, c.omega_baryon, c.hubble_param, transfer == "eisenstein-hu"), n_s, s8);
  const double gamma = p.real(section, "shape_gamma") > 0 ? p.real(section, "shape_gamma") : c.omega0 * c.hubble_param;
  return PowerSpectrum::bbks(gamma, n_s, s8);
}

}  // namespace protogal
