// protogal-fof: friends-of-friends groups for one snapshot or a series, as GADGET-4-style
// group catalogues (fof_tab_NNNN.hdf5), a CSV of each catalogue, and one CSV of the most
// massive group against time and redshift (paper Fig. 15).
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

#include "cli.hpp"
#include "csv.hpp"
#include "error.hpp"
#include "fof.hpp"
#include "log.hpp"

namespace {

std::array<bool, protogal::num_types> parse_types(const std::string& s, const char* key) {
  std::array<bool, protogal::num_types> out{};
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (item.size() != 1 || item[0] < '0' || item[0] > '5')
      throw protogal::InputError(std::string("FoF:") + key + ": expected particle types 0-5 separated by commas, got '" + s + "'");
    out[item[0] - '0'] = true;
  }
  return out;
}

/// The snapshot number from a name like snap_0012.hdf5 (or the position in the list).
std::string snapshot_number(const std::string& path, size_t index) {
  std::smatch m;
  const std::string stem = std::filesystem::path(path).stem().string();
  if (std::regex_search(stem, m, std::regex("([0-9]+)$"))) return m[1];
  return protogal::log::format("%04zu", index);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace protogal;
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
    prm.declare({.section = "FoF", .key = "primary_types", .type = ParamType::string, .default_value = "1",
                 .doc = "particle types linked, comma-separated (GADGET's default: 1, dark matter; the paper: 0, gas)"});
    prm.declare({.section = "FoF", .key = "secondary_types", .type = ParamType::string, .default_value = "",
                 .doc = "types attached to their nearest linked particle within the linking length"});
    prm.declare({.section = "FoF", .key = "linking_length", .type = ParamType::real, .default_value = "0",
                 .unit = "internal length (comoving)", .doc = "absolute linking length (0: FoF:b times the mean separation)",
                 .min = 0.0});
    prm.declare({.section = "FoF", .key = "b", .type = ParamType::real, .default_value = "0.2",
                 .doc = "linking length in units of the primaries' mean interparticle separation (from the cosmic "
                        "mean density, or the periodic box)", .min = 1e-6, .max = 1.0});
    prm.declare({.section = "FoF", .key = "overdensity", .type = ParamType::real, .default_value = "0",
                 .doc = "link only gas with SPH density above this times the cosmic mean gas density (the paper: 1000)",
                 .min = 0.0});
    prm.declare({.section = "FoF", .key = "density_min", .type = ParamType::real, .default_value = "0",
                 .unit = "internal density (comoving)", .doc = "link only gas with SPH density above this", .min = 0.0});
    prm.declare({.section = "FoF", .key = "min_length", .type = ParamType::integer, .default_value = "32",
                 .doc = "smallest group kept (GADGET's FOF_GROUP_MIN_LEN)", .min = 1.0});
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    FofOptions opt;
    opt.primary = parse_types(prm.string("FoF", "primary_types"), "primary_types");
    opt.secondary = parse_types(prm.string("FoF", "secondary_types"), "secondary_types");
    opt.linking_length = prm.real("FoF", "linking_length");
    opt.b = prm.real("FoF", "b");
    opt.overdensity = prm.real("FoF", "overdensity");
    opt.density_min = prm.real("FoF", "density_min");
    opt.min_length = size_t(prm.integer("FoF", "min_length"));
    if (std::count(opt.primary.begin(), opt.primary.end(), true) == 0)
      throw InputError("FoF:primary_types names no particle type");

    CsvTable largest;
    largest.columns = {"time", "redshift", "groups", "len", "mass", "gas_mass", "dm_mass", "mass_Msun",
                       "gas_mass_Msun", "x", "y", "z"};
    std::string units_note;
    for (size_t k = 0; k < snaps.size(); ++k) {
      const Snapshot s = read_snapshot(snaps[k]);
      log::info(describe_snapshot(snaps[k], s));
      const FofCatalogue cat = find_groups(s, opt);
      const std::string num = snapshot_number(snaps[k], k);
      const std::string tab = "fof_tab_" + num + ".hdf5";
      write_fof_catalogue(out_dir + "/" + tab, s, cat);
      // yt 4.1's FoF reader opens NAME.0.hdf5 even for a single file (GADGET-3's naming):
      // a link under that name lets yt.load("fof_tab_NNNN.hdf5") work as is.
      const std::filesystem::path link = out_dir + "/fof_tab_" + num + ".0.hdf5";
      std::error_code ec;
      std::filesystem::remove(link, ec);
      std::filesystem::create_symlink(tab, link, ec);
      const double msun = physical_scale(s.header).msun;
      units_note = log::format("masses in internal units (%.6g g%s) and in Msun; positions (centre of mass) in internal "
                               "length units (%.6g cm%s)", s.header.units.mass_g, s.header.has_cosmology ? "/h" : "",
                               s.header.units.length_cm, s.header.has_cosmology ? "/h, comoving" : "");
      CsvTable t;
      t.comments = {"friends-of-friends groups of " + snaps[k] + ": " + cat.selection, units_note,
                    "dm_mass: every non-gas type"};
      t.columns = {"rank", "len", "len_gas", "mass", "gas_mass", "dm_mass", "mass_Msun", "x", "y", "z"};
      for (size_t g = 0; g < cat.groups.size(); ++g) {
        const FofGroup& gr = cat.groups[g];
        t.rows.push_back({double(g), double(gr.len), double(gr.len_type[type_gas]), gr.mass, gr.mass_type[type_gas],
                          gr.mass - gr.mass_type[type_gas], gr.mass * msun, gr.pos[0], gr.pos[1], gr.pos[2]});
      }
      write_csv(out_dir + "/groups_" + num + ".csv", t);
      if (cat.groups.empty()) {
        largest.rows.push_back({s.header.time, s.header.redshift, 0, 0, 0, 0, 0, 0, 0, NAN, NAN, NAN});
      } else {
        const FofGroup& gr = cat.groups.front();
        const double gas = gr.mass_type[type_gas];
        largest.rows.push_back({s.header.time, s.header.redshift, double(cat.groups.size()), double(gr.len), gr.mass,
                                gas, gr.mass - gas, gr.mass * msun, gas * msun, gr.pos[0], gr.pos[1], gr.pos[2]});
      }
      log::info(log::format("%s: %zu groups (%s); largest %llu particles, %.4g Msun", snaps[k].c_str(),
                            cat.groups.size(), cat.selection.c_str(),
                            static_cast<unsigned long long>(cat.groups.empty() ? 0 : cat.groups.front().len),
                            cat.groups.empty() ? 0.0 : cat.groups.front().mass * msun));
    }
    std::sort(largest.rows.begin(), largest.rows.end());
    largest.comments = {"the largest friends-of-friends group (by particle number) of each snapshot", units_note};
    write_csv(out_dir + "/largest.csv", largest);
    return 0;
  });
}
