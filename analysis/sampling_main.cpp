// protogal-sampling: SPH sampling errors of the gas in a snapshot (paper Tables 2-3):
// sum_j (m_j/rho_j) W_ij (ideally 1) and h_i |sum_j (m_j/rho_j) grad W_ij| (ideally 0).
#include "cli.hpp"
#include "csv.hpp"
#include "log.hpp"
#include "profile.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  return cli_run_file_tool(
      argc, argv,
      {.name = "protogal-sampling",
       .description = "protogal-sampling: statistics of the SPH unit-field and gradient sums for the gas\n"
                      "particles within Sampling:rmax of the centre, densities re-solved for Sampling:neighbours.",
       .input_name = "snapshot",
       .input_help = "snapshot or initial conditions (HDF5)",
       .output_help = "CSV with one row of statistics",
       .declare = sampling_declare_params,
       .body = [](const Parameters& prm, const std::string& snap_path, const std::string& out) {
         const Snapshot snap = read_snapshot(snap_path);
         const Vec3 c(prm.real("Sampling", "centre_x"), prm.real("Sampling", "centre_y"),
                      prm.real("Sampling", "centre_z"));
         const SamplingErrors e =
             sph_sampling_errors(snap, c, prm.real("Sampling", "rmax"), prm.real("Sampling", "neighbours"));
         CsvTable t;
         t.comments = {
             "SPH sampling errors of " + snap_path +
                 log::format(" (r < %g, N_ngb = %g)", prm.real("Sampling", "rmax"), prm.real("Sampling", "neighbours")),
             "unity = sum_j (m_j/rho_j) W_ij (exact: 1); gradient = h_i |sum_j (m_j/rho_j) grad W_ij| (exact: 0); "
             "dimensionless"};
         t.columns = {"N",           "unity_mean",   "unity_sd",    "unity_min", "unity_max", "gradient_mean",
                      "gradient_sd", "gradient_min", "gradient_max"};
         t.rows = {{double(e.unity.n), e.unity.mean, e.unity.sd, e.unity.min, e.unity.max, e.gradient.mean,
                    e.gradient.sd, e.gradient.min, e.gradient.max}};
         write_csv(out, t);
         log::info(log::format("%zu particles: unity %.5f +- %.5f [%.5f, %.5f]; gradient %.5f +- %.5f [%.5f, %.5f]",
                               e.unity.n, e.unity.mean, e.unity.sd, e.unity.min, e.unity.max, e.gradient.mean,
                               e.gradient.sd, e.gradient.min, e.gradient.max));
       }});
}
