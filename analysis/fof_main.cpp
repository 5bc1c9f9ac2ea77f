// protogal-fof: friends-of-friends groups for one snapshot or a series, as GADGET-4-style
// group catalogues (fof_tab_NNNN.hdf5), a CSV of each catalogue, and one CSV of the most
// massive group against time and redshift (paper Fig. 15). Under mpirun each process reads
// its share of every snapshot and links its part of the volume (find_groups on a share);
// rank 0 writes the files.
#include <cstdio>
#include <utility>

#include "cli.hpp"
#include "fof.hpp"
#include "fof_catalogue.hpp"
#include "log.hpp"
#include "processes.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  const ProcessGroup processes(argc, argv);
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
  return processes.finish(cli_run(app, argc, argv, [&]() -> int {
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
    Snapshot last;  // the header alone: the catalogue's files need no particles
    for (size_t k = 0; k < snaps.size(); ++k) {
      SnapshotShare share = read_snapshot_share(snaps[k], processes.rank(), processes.size());
      const std::string described = describe_snapshot(snaps[k], share.snap);
      last.header = share.snap.header;
      const FofOptions for_this = options.for_snapshot(share.total);
      // Moved in: find_groups drops the particles once it has copied what it links.
      const FofCatalogue cat = find_groups(std::move(share), for_this, processes);
      if (!processes.is_root()) continue;
      log::info(described + (processes.size() > 1 ? log::format(" (rank 0's share of %d)", processes.size()) : ""));
      largest.push_back(write_fof_outputs(out_dir, snaps[k], snapshot_number(snaps[k], k), last, cat));
      log::info(log::format("%s: %zu groups (%s); largest %llu particles", snaps[k].c_str(), cat.groups.size(),
                            cat.selection.c_str(),
                            static_cast<unsigned long long>(cat.groups.empty() ? 0 : cat.groups.front().len)));
    }
    if (processes.is_root()) write_csv(out_dir + "/largest.csv", largest_group_table(std::move(largest), last));
    return 0;
  }));
}
