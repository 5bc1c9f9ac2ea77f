// protogal-power: the matter power spectrum of a periodic snapshot (ours or another code's).
#include <cstdio>

#include "cli.hpp"
#include "log.hpp"
#include "power.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  CLI::App app{"protogal-power: the matter power spectrum P(k) of a periodic snapshot (CIC or TSC mesh, window "
               "divided out, shot noise removed, folded beyond the mesh's Nyquist frequency).",
               "protogal-power"};
  CommonOptions common;
  std::string snap_path, param_file, out;
  app.add_option("snapshot", snap_path, "periodic snapshot (HDF5 or GADGET binary)")->required();
  app.add_option("params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "CSV: k, P(k), shot noise, modes")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    power_declare_params(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const Snapshot s = read_snapshot(snap_path);
    log::info(describe_snapshot(snap_path, s));
    write_csv(out, snapshot_power(prm, s, snap_path));
    log::info("wrote " + out);
    return 0;
  });
}
