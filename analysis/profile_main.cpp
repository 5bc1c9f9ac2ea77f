// protogal-profile: radial gas profiles of a snapshot (density, pressure, internal energy,
// radial velocity, Mach number; paper Fig. 4), optionally against the 1-D reference.
#include <cstdio>

#include "cli.hpp"
#include "csv.hpp"
#include "data_files.hpp"
#include "error.hpp"
#include "log.hpp"
#include "profile.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  CLI::App app{"protogal-profile: mass-weighted radial profiles of the gas in logarithmic shells.\n"
               "With Profile:reference (a ppm1oaf-format 1-D solution) it also reports the mean\n"
               "|log10(rho/rho_ref)| of the particles between Profile:compare_rmin and compare_rmax.",
               "protogal-profile"};
  CommonOptions common;
  std::string snap_path, param_file, out, summary, reference_out;
  app.add_option("snapshot", snap_path, "snapshot (HDF5)")->required();
  app.add_option("params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "profile CSV")->required();
  app.add_option("-s,--summary", summary, "CSV with the reference comparison (needs Profile:reference)");
  app.add_option("--reference-profile", reference_out,
                 "CSV of the reference solution itself in the snapshot's units, for plots (needs Profile:reference)");
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    profile_declare_params(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const Snapshot snap = read_snapshot(snap_path);
    const Vec3 c(prm.real("Profile", "centre_x"), prm.real("Profile", "centre_y"), prm.real("Profile", "centre_z"));
    const auto bins = gas_radial_profile(snap, c, prm.real("Profile", "rmin"), prm.real("Profile", "rmax"),
                                         static_cast<int>(prm.integer("Profile", "bins")), prm.real("Profile", "gamma"));
    CsvTable t;
    t.comments = {"gas radial profile of " + snap_path + log::format(" at time %.6g", snap.header.time),
                  log::format("time: %.17g", snap.header.time),
                  "mass-weighted shell means; internal units (r: length, rho: mass/length^3, P: mass/(length "
                  "time^2), u and v_r: velocity^2 and velocity); mach = |v_r| / sound speed"};
    t.columns = {"r_lo", "r_hi", "r", "N", "rho", "P", "u", "v_r", "mach"};
    for (const auto& b : bins)
      if (b.n > 0)
        t.rows.push_back({b.r_lo, b.r_hi, b.r, double(b.n), b.density, b.pressure, b.internal_energy,
                          b.radial_velocity, b.mach});
    const std::string ref_name = prm.string("Profile", "reference");
    if (!ref_name.empty()) {
      const std::string ref_path = resolve_data_file(ref_name, kEvrardReferences, "Profile:reference");
      const ReferenceProfile ref = read_ppm_reference(ref_path);
      const double lo = prm.real("Profile", "compare_rmin"), hi = prm.real("Profile", "compare_rmax");
      const double dev = mean_log_density_deviation(snap, c, ref, lo, hi);
      t.comments.push_back(log::format("mean |log10(rho/rho_ref)| over %g < r < %g: %.4f (reference %s)", lo, hi, dev,
                                       ref_path.c_str()));
      log::info(log::format("t = %g: mean |log10(rho/rho_ref)| over %g < r < %g = %.4f", snap.header.time, lo, hi, dev));
      if (!reference_out.empty()) write_csv(reference_out, reference_table(ref, ref_path, prm.real("Profile", "gamma")));
      if (!summary.empty()) {
        CsvTable s;
        s.comments = {"density against the 1-D reference " + ref_path + " for " + snap_path};
        s.columns = {"time", "compare_rmin", "compare_rmax", "mean_abs_log10_rho_ratio"};
        s.rows = {{snap.header.time, lo, hi, dev}};
        write_csv(summary, s);
      }
    } else if (!summary.empty() || !reference_out.empty()) {
      throw InputError(std::string(summary.empty() ? "--reference-profile" : "--summary") + " needs Profile:reference");
    }
    write_csv(out, t);
    return 0;
  });
}
