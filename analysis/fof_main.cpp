// protogal-fof: friends-of-friends groups for one snapshot or a series, as GADGET-4-style
// group catalogues (fof_tab_NNNN.hdf5), a CSV of each catalogue, and one CSV of the most
// massive group against time and redshift (paper Fig. 15).
#include <cstdio>

#include "cli.hpp"
#include "fof.hpp"
#include "fof_catalogue.hpp"
#include "log.hpp"
#include "processes.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  const ProcessGroup processes(argc, argv);
  if (const int refused = refuse_several_processes(processes, "protogal-fof")) return refused;
  CLI::App app{"protogal-fof: friends-of-friends group catalogues (GADGET-4 fof_tab format) for snapshots,\n"
               "and the most massive group against time and redshift.",
               "protogal-fof"};
  CommonOptions common;
  std::vector<std::string> snaps;
  std::string param_file, out_dir;
  app.add_option("snapshots", snaps, "snapshots (HDF5, ours or another code's)")->required();
  app.add_option("-p,--params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out_dir,
                 "folder for fof_tab_NNNN.hdf5, groups_NNNN.csv and largest.csv")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    FofOptions::declare(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const FofOptions options = FofOptions::from(prm);
    std::vector<std::vector<double>> largest;
    Snapshot last;
    for (size_t k = 0; k < snaps.size(); ++k) {
      last = read_snapshot(snaps[k]);
      log::info(describe_snapshot(snaps[k], last));
      const FofCatalogue cat = find_groups(last, options.for_snapshot(last.particles));
      largest.push_back(write_fof_outputs(out_dir, snaps[k], snapshot_number(snaps[k], k), last, cat));
      log::info(log::format("%s: %zu groups (%s); largest %llu particles", snaps[k].c_str(), cat.groups.size(),
                            cat.selection.c_str(),
                            static_cast<unsigned long long>(cat.groups.empty() ? 0 : cat.groups.front().len)));
    }
    write_csv(out_dir + "/largest.csv", largest_group_table(std::move(largest), last));
    return 0;
  });
}
