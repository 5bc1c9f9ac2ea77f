// protogal-power: the matter power spectrum of a periodic snapshot (ours or another code's).
#include "cli.hpp"
#include "log.hpp"
#include "power.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  return cli_run_file_tool(
      argc, argv,
      {.name = "protogal-power",
       .description = "protogal-power: the matter power spectrum P(k) of a periodic snapshot (CIC or TSC mesh, window "
                      "divided out, shot noise removed, folded beyond the mesh's Nyquist frequency).",
       .input_name = "snapshot",
       .input_help = "periodic snapshot (HDF5 or GADGET binary)",
       .output_help = "CSV: k, P(k), shot noise, modes",
       .declare = power_declare_params,
       .body = [](const Parameters& prm, const std::string& snap_path, const std::string& out) {
         const Snapshot s = read_snapshot(snap_path);
         log::info(describe_snapshot(snap_path, s));
         write_csv(out, snapshot_power(prm, s, snap_path));
         log::info("wrote " + out);
       }});
}
