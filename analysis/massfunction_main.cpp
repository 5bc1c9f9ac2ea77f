// protogal-massfunction: the halo mass function of a periodic group catalogue against the
// fits of Warren et al. (2006) and Sheth & Tormen (1999).
#include <cstdio>

#include "cli.hpp"
#include "log.hpp"
#include "massfunction.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  CLI::App app{"protogal-massfunction: dn/dln M of a FoF catalogue (protogal-fof's or GADGET-4's fof_tab) of a "
               "periodic box, binned in log M with Poisson errors, against Warren et al. 2006 and Sheth & Tormen 1999 "
               "from the linear power spectrum of the MassFunction parameters.",
               "protogal-massfunction"};
  CommonOptions common;
  std::string cat_path, param_file, out;
  app.add_option("catalogue", cat_path, "group catalogue (fof_tab_NNNN.hdf5)")->required();
  app.add_option("params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "CSV: mass bins, measured dn/dln M, the fits")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    massfunction_declare_params(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const HaloCatalogue cat = read_halo_catalogue(cat_path);
    log::info(log::format("%s: %zu groups, z = %g, box %g Mpc/h", cat_path.c_str(), cat.mass.size(), cat.redshift,
                          cat.box));
    write_csv(out, mass_function_table(prm, cat));
    log::info("wrote " + out);
    return 0;
  });
}
