// protogal-rotcurve: circular-velocity curves V_c = (G M(<r)/r)^1/2 of all matter, gas and
// dark matter about a given or a shrinking-sphere centre.
#include <cstdio>

#include "cli.hpp"
#include "csv.hpp"
#include "galaxy.hpp"
#include "log.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  CLI::App app{"protogal-rotcurve: circular velocity against radius for all matter, gas and dark matter.", "protogal-rotcurve"};
  CommonOptions common;
  std::string snap_path, param_file, out;
  app.add_option("snapshot", snap_path, "snapshot (HDF5)")->required();
  app.add_option("params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "CSV: r, enclosed masses, V_c")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    declare_centre_params(prm, "Rotcurve");
    prm.declare({.section = "Rotcurve", .key = "rmin", .type = ParamType::real, .default_value = "0.5",
                 .unit = "internal length", .doc = "innermost radius (log bins) or 0 (linear bins)", .min = 0.0});
    prm.declare({.section = "Rotcurve", .key = "rmax", .type = ParamType::real, .default_value = "50",
                 .unit = "internal length", .doc = "outermost radius", .min = 1e-300});
    prm.declare({.section = "Rotcurve", .key = "bins", .type = ParamType::integer, .default_value = "40",
                 .doc = "number of radii", .min = 1.0, .max = 100000.0});
    prm.declare({.section = "Rotcurve", .key = "spacing", .type = ParamType::string, .default_value = "log",
                 .doc = "log or linear radii", .choices = {"log", "linear"}});
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const Snapshot s = read_snapshot(snap_path);
    const Vec3 c = centre_from_params(prm, "Rotcurve", s.particles);
    const auto& u = s.header.units;
    const auto curve = rotation_curve(s.particles, c, prm.real("Rotcurve", "rmin"), prm.real("Rotcurve", "rmax"),
                                      static_cast<int>(prm.integer("Rotcurve", "bins")),
                                      prm.string("Rotcurve", "spacing") == "log", u.G);
    CsvTable t;
    t.comments = {"circular velocity (G M(<r)/r)^1/2 of " + snap_path + log::format(" at time %.6g", s.header.time),
                  log::format("centre (%.8g, %.8g, %.8g); internal units: length %.6e cm, mass %.6e g, velocity %.6e cm/s",
                              c[0], c[1], c[2], u.length_cm, u.mass_g, u.velocity_cm_per_s),
                  "dm = every non-gas particle type"};
    t.columns = {"r", "M_all", "M_gas", "M_dm", "vc_all", "vc_gas", "vc_dm"};
    for (const auto& b : curve) t.rows.push_back({b.r, b.m_all, b.m_gas, b.m_dm, b.vc_all, b.vc_gas, b.vc_dm});
    write_csv(out, t);
    return 0;
  });
}
