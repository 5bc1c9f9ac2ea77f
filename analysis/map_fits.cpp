#include "map_fits.hpp"

#include <fitsio.h>

#include "atomic_file.hpp"
#include "error.hpp"
#include "protogal_version.hpp"

namespace protogal {

namespace {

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

void write_map_fits(const std::string& out, const std::string& snap_path, const Snapshot& s, const MapFrame& fr,
                    double frame_kpc, const std::vector<MapLayer>& layers) {
  const ParticleStore& p = s.particles;
  const SnapshotHeader& hd = s.header;
  const PhysicalScale phys = physical_scale(hd);
  const double a = phys.a, h = phys.h, kpc = phys.kpc, msun = phys.msun;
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
  key(f, "FRAME", frame_kpc, "[kpc] side of each view (physical)", st);
  key(f, "DEPTH", fr.depth * kpc, "[kpc] depth of the projected slab (physical)", st);
  for (int d = 0; d < 3; ++d)
    key(f, ("CENTER" + std::string(1, "XYZ"[d])).c_str(), fr.centre[d] * kpc, "[kpc] centre (physical)", st);
  fits_write_chksum(f, &st);
  fits_check(st, out);
  const int n = fr.pixels;
  for (const MapLayer& L : layers)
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
}

}  // namespace protogal
