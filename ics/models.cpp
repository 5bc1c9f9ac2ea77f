#include "models.hpp"

#include "box.hpp"
#include "cdm.hpp"
#include "error.hpp"
#include "evrard.hpp"
#include "king.hpp"
#include "rotating.hpp"

namespace protogal {

const std::vector<IcModel>& ic_models() {
  static const std::vector<IcModel> models = {
      {"king", "King (1966) model in G = M = 1, <v^2> = 1 units (paper Sect. 4.1)", king_declare_params, king_make},
      {"evrard", "Evrard (1988) cold gas sphere, rho ~ 1/r, G = M = R = 1 (paper Sect. 4.2)", evrard_declare_params,
       evrard_make},
      {"rotating-sphere", "rotating rho ~ 1/r sphere of gas and dark matter, kpc / 4.71 Myr units (paper Sect. 4.3)",
       rotating_declare_params, rotating_make},
      {"cdm-sphere", "CDM proto-galaxy: constrained BBKS peak, Zel'dovich ICs at z_start, GADGET units (paper Sect. 4.4)",
       cdm_declare_params, [](const Parameters& p) { return cdm_make(p); }},
      {"cdm-box", "periodic LCDM box: N^3 dark matter (and gas), Zel'dovich or 2LPT at z_start, GADGET units",
       box_declare_params, box_make},
  };
  return models;
}

const IcModel& ic_model(const std::string& name) {
  std::string known;
  for (const auto& m : ic_models()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InputError("unknown model '" + name + "' (known models: " + known + ")");
}

}  // namespace protogal
