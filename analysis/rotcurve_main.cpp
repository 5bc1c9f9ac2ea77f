// protogal-rotcurve: circular-velocity curves V_c = (G M(<r)/r)^1/2 of all matter, gas and
// dark matter about a given or a shrinking-sphere centre.
#include "cli.hpp"
#include "csv.hpp"
#include "galaxy.hpp"
#include "log.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  return cli_run_file_tool(
      argc, argv,
      {.name = "protogal-rotcurve",
       .description = "protogal-rotcurve: circular velocity against radius for all matter, gas and dark matter.",
       .input_name = "snapshot",
       .input_help = "snapshot (HDF5)",
       .output_help = "CSV: r, enclosed masses, V_c",
       .declare = rotcurve_declare_params,
       .body = [](const Parameters& prm, const std::string& snap_path, const std::string& out) {
         const Snapshot s = read_snapshot(snap_path);
         log::info(describe_snapshot(snap_path, s));
         const Vec3 c = centre_from_params(prm, "Rotcurve", s.particles);
         const auto& u = s.header.units;
         // Radii in physical kpc; in a cosmological file r_phys = a r and V^2 = G M / (a r), which
         // the internal-unit curve gives with G / a (the h factors cancel in G M / r).
         const PhysicalScale phys = physical_scale(s.header);
         const auto curve =
             rotation_curve(s.particles, c, prm.real("Rotcurve", "rmin") / phys.kpc,
                            prm.real("Rotcurve", "rmax") / phys.kpc, static_cast<int>(prm.integer("Rotcurve", "bins")),
                            prm.string("Rotcurve", "spacing") == "log", u.G / phys.a);
         CsvTable t;
         t.comments = {
             "circular velocity (G M(<r)/r)^1/2 of " + snap_path +
                 log::format(" at time %.6g (z = %g)", s.header.time, s.header.redshift),
             log::format("centre (%.8g, %.8g, %.8g) internal; r in internal (comoving) length units and r_kpc in "
                         "physical kpc; masses internal (%.6e g%s) and M_all_Msun; velocities physical, internal "
                         "velocity units (%.6e cm/s)",
                         c[0], c[1], c[2], u.mass_g, s.header.has_cosmology ? "/h" : "", u.velocity_cm_per_s),
             "dm = every non-gas particle type; vc_*_kms: the velocities in km/s"};
         t.columns = {"r",      "r_kpc",  "M_all", "M_gas",      "M_dm",       "M_all_Msun",
                      "vc_all", "vc_gas", "vc_dm", "vc_all_kms", "vc_gas_kms", "vc_dm_kms"};
         const double kms = u.velocity_cm_per_s / 1e5;
         for (const auto& b : curve)
           t.rows.push_back({b.r, b.r * phys.kpc, b.m_all, b.m_gas, b.m_dm, b.m_all * phys.msun, b.vc_all, b.vc_gas,
                             b.vc_dm, b.vc_all * kms, b.vc_gas * kms, b.vc_dm * kms});
         write_csv(out, t);
       }});
}
