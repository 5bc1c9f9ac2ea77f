// protogal-map: three orthogonal projections (x-y, x-z, y-z) of gas and dark matter around a
// centre, as SPH-kernel-smoothed surface density in M_sun/kpc^2 (physical), written as FITS
// with CFITSIO: an empty primary HDU with the snapshot's metadata, one image HDU per
// species and view with a linear WCS in physical kpc (docs/file-formats.md). Plot it with
// pipelines/common/plot_map.py.
#include <fitsio.h>

#include <cstdio>

#include "atomic_file.hpp"
#include "cli.hpp"
#include "error.hpp"
#include "galaxy.hpp"
#include "log.hpp"
#include "map.hpp"
#include "protogal_version.hpp"

namespace {

using namespace protogal;

/// Throws InputError with CFITSIO's message when `status` is set.
void fits_check(int status, const std::string& path) {
  if (status == 0) return;
  char msg[FLEN_STATUS];
  fits_get_errstatus(status, msg);
  throw InputError("'" + path + "': CFITSIO error " + std::to_string(status) + ": " + msg);
}

void key(fitsfile* f, const char* name, double v, const char* comment, int& st) {
  fits_update_key(f, TDOUBLE, name, &v, comment, &st);
}
void key(fitsfile* f, const char* name, const std::string& v, const char* comment, int& st) {
  fits_update_key(f, TSTRING, name, const_cast<char*>(v.c_str()), comment, &st);
}

}  // namespace

int main(int argc, char** argv) {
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
    prm.declare({.section = "Map", .key = "frame", .type = ParamType::real, .default_value = "136",
                 .unit = "kpc (physical)", .doc = "side of each square view (the paper: 136 kpc)", .min = 1e-300});
    prm.declare({.section = "Map", .key = "depth", .type = ParamType::real, .default_value = "0", .unit = "kpc (physical)",
                 .doc = "depth of the projected slab along the line of sight (0: the frame side)", .min = 0.0});
    prm.declare({.section = "Map", .key = "pixels", .type = ParamType::integer, .default_value = "256",
                 .doc = "pixels along each side", .min = 8.0, .max = 16384.0});
    prm.declare({.section = "Map", .key = "species", .type = ParamType::string, .default_value = "auto",
                 .doc = "gas, dm (every non-gas type), both, or auto (whichever of the two the snapshot has)",
                 .choices = {"auto", "gas", "dm", "both"}});
    prm.declare({.section = "Map", .key = "dm_neighbours", .type = ParamType::real, .default_value = "32",
                 .doc = "neighbour number of the dark matter's smoothing lengths", .min = 4.0, .max = 1000.0});
    declare_centre_params(prm, "Map");
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    const Snapshot s = read_snapshot(snap_path);
    const ParticleStore& p = s.particles;
    const SnapshotHeader& hd = s.header;
    log::info(describe_snapshot(snap_path, s));
    const PhysicalScale phys = physical_scale(hd);
    const double a = phys.a, h = phys.h, kpc = phys.kpc, msun = phys.msun;
    MapFrame fr;
    fr.centre = centre_from_params(prm, "Map", p);
    fr.side = prm.real("Map", "frame") / kpc;
    fr.depth = (prm.real("Map", "depth") > 0 ? prm.real("Map", "depth") : prm.real("Map", "frame")) / kpc;
    fr.pixels = int(prm.integer("Map", "pixels"));
    const size_t ng = p.count(type_gas);
    std::string species = prm.string("Map", "species");
    if (species == "auto") {
      species = ng == 0 ? "dm" : ng == p.size() ? "gas" : "both";
      if (species != "both")
        log::info(log::format("'%s' has %s particles only: mapping %s", snap_path.c_str(), ng ? "gas" : "non-gas",
                              ng ? "the gas" : "the dark matter"));
    }
    struct Layer {
      std::string name;
      std::vector<uint32_t> which;
      std::vector<double> h;
    };
    std::vector<Layer> layers;
    if (species != "dm") {
      if (ng == 0) throw InputError("'" + snap_path + "' has no gas particles (Map:species " + species + ")");
      Layer g{"GAS", {}, {}};
      for (uint32_t i = 0; i < ng; ++i) {
        g.which.push_back(i);
        g.h.push_back(p.smoothing_length[i]);
      }
      layers.push_back(std::move(g));
    }
    if (species != "gas") {
      Layer d{"DM", {}, {}};
      for (uint32_t i = uint32_t(ng); i < p.size(); ++i) d.which.push_back(i);
      if (d.which.empty()) throw InputError("'" + snap_path + "' has no dark-matter particles (Map:species " + species + ")");
      d.h = adaptive_smoothing(p, d.which, prm.real("Map", "dm_neighbours"));
      layers.push_back(std::move(d));
    }
    ensure_parent_directory(out);
    AtomicPath tmp(out);
    int st = 0;
    fitsfile* f = nullptr;
    fits_create_file(&f, ("!" + tmp.temp()).c_str(), &st);
    fits_check(st, out);
    fits_create_img(f, FLOAT_IMG, 0, nullptr, &st);
    key(f, "ORIGIN", std::string("protogal"), "software that made this file", st);
    key(f, "CODEVER", std::string(build::version) + " " + build::git_commit, "protogal version and git commit", st);
    key(f, "SNAPSHOT", snap_path, "snapshot projected", st);
    key(f, "TIME", hd.time, "snapshot Time (scale factor when comoving)", st);
    key(f, "REDSHIFT", hd.redshift, "", st);
    key(f, "SCALEFAC", a, "scale factor used for physical lengths", st);
    key(f, "HUBBLE", h, "h = H0 / (100 km/s/Mpc)", st);
    key(f, "OMEGAM", hd.cosmology.omega0, "", st);
    key(f, "OMEGAL", hd.cosmology.omega_lambda, "", st);
    key(f, "FRAME", prm.real("Map", "frame"), "[kpc] side of each view (physical)", st);
    key(f, "DEPTH", fr.depth * kpc, "[kpc] depth of the projected slab (physical)", st);
    for (int d = 0; d < 3; ++d)
      key(f, ("CENTER" + std::string(1, "XYZ"[d])).c_str(), fr.centre[d] * kpc, "[kpc] centre (physical)", st);
    fits_write_chksum(f, &st);
    fits_check(st, out);
    const int n = fr.pixels;
    for (const Layer& L : layers)
      for (const MapView& v : map_views()) {
        const std::vector<double> sigma = surface_density(p, L.which, L.h, fr, v);
        std::vector<float> img(sigma.size());
        const double to_msun_kpc2 = msun / (kpc * kpc);
        for (size_t k = 0; k < sigma.size(); ++k) img[k] = float(sigma[k] * to_msun_kpc2);
        long naxes[2] = {n, n}, first[2] = {1, 1};
        fits_create_img(f, FLOAT_IMG, 2, naxes, &st);
        fits_write_pix(f, TFLOAT, first, long(img.size()), img.data(), &st);
        const char* axes = "xyz";
        key(f, "EXTNAME", L.name + "_" + v.name, "species and view", st);
        key(f, "BUNIT", std::string("Msun/kpc2"), "surface density unit", st);
        key(f, "BTYPE", std::string("surface density"), L.name == "GAS" ? "gas, SPH kernel" : "dark matter, adaptive kernel", st);
        key(f, "PROJAXIS", std::string(1, axes[v.w]), "line of sight", st);
        key(f, "WCSNAME", std::string("physical"), "", st);
        for (int ax = 0; ax < 2; ++ax) {
          const std::string k = std::to_string(ax + 1);
          const int dim = ax == 0 ? v.u : v.v;
          key(f, ("CTYPE" + k).c_str(), std::string("LINEAR"), std::string(1, axes[dim]).c_str(), st);
          key(f, ("CUNIT" + k).c_str(), std::string("kpc"), "", st);
          key(f, ("CRPIX" + k).c_str(), 0.5 * n + 0.5, "reference pixel: the frame centre", st);
          key(f, ("CRVAL" + k).c_str(), fr.centre[dim] * kpc, "[kpc] coordinate there (physical)", st);
          key(f, ("CDELT" + k).c_str(), fr.side / n * kpc, "[kpc] pixel size", st);
        }
        fits_write_chksum(f, &st);
        fits_check(st, out);
      }
    fits_close_file(f, &st);
    fits_check(st, out);
    tmp.commit();
    log::info(log::format("wrote %s: %zu species x 3 views, %d^2 pixels of %.4g kpc, centre (%.4g, %.4g, %.4g) kpc",
                          out.c_str(), layers.size(), n, fr.side / n * kpc, fr.centre[0] * kpc, fr.centre[1] * kpc,
                          fr.centre[2] * kpc));
    return 0;
  });
}
