// protogal-profile: radial gas profiles of a snapshot (density, pressure, internal energy,
// radial velocity, Mach number; paper Fig. 4), optionally against the 1-D reference.
#include <cmath>
#include <cstdio>

#include "cli.hpp"
#include "csv.hpp"
#include "data_files.hpp"
#include "error.hpp"
#include "log.hpp"
#include "profile.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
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
    prm.declare({.section = "Profile", .key = "rmin", .type = ParamType::real, .default_value = "0.005",
                 .unit = "internal length", .doc = "inner edge of the first shell", .min = 1e-300});
    prm.declare({.section = "Profile", .key = "rmax", .type = ParamType::real, .default_value = "2",
                 .unit = "internal length", .doc = "outer edge of the last shell", .min = 1e-300});
    prm.declare({.section = "Profile", .key = "bins", .type = ParamType::integer, .default_value = "40",
                 .doc = "number of logarithmic shells", .min = 1.0, .max = 100000.0});
    prm.declare({.section = "Profile", .key = "gamma", .type = ParamType::real, .default_value = "1.6666666666666667",
                 .doc = "adiabatic index for P = (gamma - 1) rho u", .min = 1.0001});
    for (const char* k : {"centre_x", "centre_y", "centre_z"})
      prm.declare({.section = "Profile", .key = k, .type = ParamType::real, .default_value = "0",
                   .unit = "internal length", .doc = "profile centre"});
    prm.declare({.section = "Profile", .key = "reference", .type = ParamType::string, .default_value = "",
                 .doc = "1-D reference profile in GADGET-4's ppm1oaf format: a file, or a name from data/evrard "
                        "(ppm1oaf_SM93_t0.8, Steinmetz & Mueller 1993 at t = 0.8); empty: none"});
    prm.declare({.section = "Profile", .key = "compare_rmin", .type = ParamType::real, .default_value = "0.05",
                 .unit = "internal length", .doc = "inner radius of the density comparison"});
    prm.declare({.section = "Profile", .key = "compare_rmax", .type = ParamType::real, .default_value = "0.8",
                 .unit = "internal length", .doc = "outer radius of the density comparison"});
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
      if (!reference_out.empty()) {
        const double gamma = prm.real("Profile", "gamma");
        CsvTable r;
        r.comments = {"1-D reference solution " + ref_path + " in G = M = R = 1 units (docs/physics.md#evrard-reference)",
                      "r: length, rho: mass/length^3, P: mass/(length time^2), u and v_r: velocity^2 and velocity"};
        r.columns = {"r", "rho", "P", "u", "v_r", "mach"};
        for (size_t k = 0; k < ref.r.size(); ++k) {
          const double rho = ref.density[k], P = ref.pressure[k], v = ref.velocity[k];
          r.rows.push_back({ref.r[k], rho, P, P / ((gamma - 1) * rho), v, std::fabs(v) / std::sqrt(gamma * P / rho)});
        }
        write_csv(reference_out, r);
      }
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
