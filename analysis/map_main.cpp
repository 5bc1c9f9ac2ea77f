// protogal-map: three orthogonal projections (x-y, x-z, y-z) of gas and dark matter around a
// centre, as SPH-kernel-smoothed surface density in M_sun/kpc^2 (physical), written as FITS
// (map_fits.hpp). Plot it with pipelines/common/plot_map.py.
#include <cstdio>

#include "cli.hpp"
#include "galaxy.hpp"
#include "log.hpp"
#include "map.hpp"
#include "map_fits.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  CLI::App app{"protogal-map: gas and dark-matter surface density in three orthogonal views (FITS, M_sun/kpc^2).",
               "protogal-map"};
  CommonOptions common;
  std::string snap_path, param_file, out;
  app.add_option("snapshot", snap_path, "snapshot (HDF5, ours or another code's)")->required();
  app.add_option("-p,--params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", out, "FITS file")->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    MapSettings::declare(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const MapSettings set = MapSettings::from(prm);
    const Snapshot s = read_snapshot(snap_path);
    log::info(describe_snapshot(snap_path, s));
    const double kpc = physical_scale(s.header).kpc;
    MapFrame fr;
    fr.centre = centre_from_params(prm, "Map", s.particles);
    fr.side = set.frame_kpc / kpc;
    fr.depth = (set.depth_kpc > 0 ? set.depth_kpc : set.frame_kpc) / kpc;
    fr.pixels = set.pixels;
    const std::vector<MapLayer> layers = map_layers(s.particles, snap_path, set.species, set.dm_neighbours);
    write_map_fits(out, snap_path, s, fr, set.frame_kpc, layers);
    log::info(log::format("wrote %s: %zu species x 3 views, %d^2 pixels of %.4g kpc, centre (%.4g, %.4g, %.4g) kpc",
                          out.c_str(), layers.size(), fr.pixels, fr.side / fr.pixels * kpc, fr.centre[0] * kpc,
                          fr.centre[1] * kpc, fr.centre[2] * kpc));
    return 0;
  });
}
