// protogal-hotgas: the mass fraction of gas hotter than a threshold, for one snapshot or a
// series (paper Figs. 10 and 16), with T from u and mu in ionisation equilibrium: the
// simulator's own cooling tables.
#include <cstdio>

#include "cli.hpp"
#include "csv.hpp"
#include "data_files.hpp"
#include "error.hpp"
#include "galaxy.hpp"
#include "log.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  CLI::App app{"protogal-hotgas: hot-gas mass fraction against time (or redshift) for a series of snapshots.",
               "protogal-hotgas"};
  CommonOptions common;
  std::vector<std::string> snaps;
  std::string param_file, out;
  app.add_option("snapshots", snaps, "snapshots (HDF5), in any order")->required();
  app.add_option("-p,--params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "CSV: time, redshift, gas mass, hot mass, hot fraction")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    hotgas_declare_params(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const std::string table_name = prm.string("Hotgas", "table");
    const std::string table_path = table_name.empty() ? "" : resolve_data_file(table_name, kCoolingTables, "Hotgas:table");
    CoolingTable table = table_path.empty() ? CoolingTable::primordial(prm.real("Hotgas", "hydrogen_fraction"))
                                            : CoolingTable::sutherland_dopita(table_path);
    table.set_gamma(prm.real("Hotgas", "gamma"));
    const Vec3 c(prm.real("Hotgas", "centre_x"), prm.real("Hotgas", "centre_y"), prm.real("Hotgas", "centre_z"));
    const double T = prm.real("Hotgas", "T_threshold"), radius = prm.real("Hotgas", "radius");
    CsvTable t;
    t.comments = {log::format("hot gas: T > %g K, gamma = %.6g (mu from the snapshot's ElectronAbundance where "
                              "present, else in collisional ionisation equilibrium, %s)%s", T, table.gamma(),
                              table_path.empty() ? "primordial KWH96" : table_path.c_str(),
                              radius > 0 ? log::format(", within r = %g of the centre", radius).c_str() : ""),
                  "time in the snapshots' units; masses in internal mass units"};
    t.columns = {"time", "redshift", "gas_mass", "hot_mass", "hot_fraction"};
    for (const auto& path : snaps) {
      const Snapshot s = read_snapshot(path);
      log::info(describe_snapshot(path, s));
      if (s.particles.count(type_gas) == 0) throw InputError("'" + path + "' has no gas particles: no hot-gas fraction");
      const bool ne = !s.electron_abundance.empty();
      if (ne) log::info(path + ": temperatures from its ElectronAbundance");
      const HotGas h = hot_gas(s.particles, table, s.header.units.specific_energy_cgs(), T, c, radius,
                               ne ? &s.electron_abundance : nullptr);
      t.rows.push_back({s.header.time, s.header.redshift, h.gas_mass, h.hot_mass, h.fraction()});
    }
    std::sort(t.rows.begin(), t.rows.end());
    write_csv(out, t);
    return 0;
  });
}
