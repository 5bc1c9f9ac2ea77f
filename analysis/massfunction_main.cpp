// protogal-massfunction: the halo mass function of a periodic group catalogue against the
// fits of Warren et al. (2006) and Sheth & Tormen (1999).
#include "cli.hpp"
#include "log.hpp"
#include "massfunction.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  return cli_run_file_tool(
      argc, argv,
      {.name = "protogal-massfunction",
       .description = "protogal-massfunction: dn/dln M of a FoF catalogue (protogal-fof's or GADGET-4's fof_tab) of a "
                      "periodic box, binned in log M with Poisson errors, against Warren et al. 2006 and Sheth & "
                      "Tormen 1999 from the linear power spectrum of the MassFunction parameters.",
       .input_name = "catalogue",
       .input_help = "group catalogue (fof_tab_NNNN.hdf5)",
       .output_help = "CSV: mass bins, measured dn/dln M, the fits",
       .declare = massfunction_declare_params,
       .body = [](const Parameters& prm, const std::string& cat_path, const std::string& out) {
         const HaloCatalogue cat = read_halo_catalogue(cat_path);
         log::info(log::format("%s: %zu groups, z = %g, box %g Mpc/h", cat_path.c_str(), cat.mass.size(), cat.redshift,
                               cat.box));
         write_csv(out, mass_function_table(prm, cat));
         log::info("wrote " + out);
       }});
}
