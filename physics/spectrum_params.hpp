// The cosmology and linear power spectrum of a model's parameters, declared once for the
// CDM sphere (section CDM) and the periodic box (section Box): Omega0, OmegaLambda,
// OmegaBaryon, HubbleParam, spectral_index, sigma8 and the transfer function with its options.
#pragma once
#include <string>

#include "cosmology.hpp"
#include "params.hpp"
#include "power_spectrum.hpp"

namespace protogal {

/// Defaults of one model (as text, as Parameters takes them).
struct CosmologyDefaults {
  const char* omega0;
  const char* omega_lambda;
  const char* omega_baryon;
  const char* hubble;
  const char* spectral_index;
  const char* sigma8;
  const char* transfer;
};

void declare_cosmology_params(Parameters& p, const std::string& section, const CosmologyDefaults& d);
/// The cosmology; InputError when OmegaBaryon is not below Omega0.
Cosmology cosmology_from_params(const Parameters& p, const std::string& section);
/// P(k) at z = 0 in Mpc/h, normalised to sigma8.
PowerSpectrum spectrum_from_params(const Parameters& p, const std::string& section);

}  // namespace protogal
