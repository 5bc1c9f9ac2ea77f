// Projected maps (paper Figs. 7-8, 12-14): SPH-kernel-smoothed surface density of gas (its
// own smoothing lengths) and dark matter (smoothing lengths from the simulator's density
// solver with a neighbour number of its own), in three orthogonal views around a centre,
// written as FITS images with a linear WCS (docs/file-formats.md).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

/// The M4 kernel integrated along the line of sight, h^2 W_2D(R/h), by GSL quadrature
/// into a table (support 2h).
double projected_kernel(double q);

struct MapFrame {
  Vec3 centre = Vec3::Zero();  ///< internal (comoving) units
  double side = 136;           ///< frame side, internal length
  double depth = 136;          ///< slab depth along the line of sight, internal length
  int pixels = 256;
};

/// One view: axes (u, v) of the image, w the line of sight; 0 = x, 1 = y, 2 = z.
struct MapView {
  int u, v, w;
  const char* name;  ///< "XY", "XZ", "YZ"
};
const std::array<MapView, 3>& map_views();

/// Surface density [mass / length^2, internal units] of the particles `which` in `view`:
/// row-major, image row j (v) by column i (u), pixel (0, 0) at the frame's lower-left
/// corner. Each particle inside the slab spreads its mass over the pixels its kernel
/// reaches, normalised so that it deposits exactly its mass (the part falling outside the
/// frame is lost); h below half a pixel puts it all in its pixel.
std::vector<double> surface_density(const ParticleStore& p, const std::vector<uint32_t>& which,
                                    const std::vector<double>& h, const MapFrame& frame, const MapView& view);

/// The Map section of protogal-map's parameters (with the centre's, galaxy.hpp).
struct MapSettings {
  double frame_kpc = 136, depth_kpc = 0;  ///< physical; depth 0: the frame side
  int pixels = 256;
  std::string species = "auto";  ///< gas, dm, both, or auto (what the snapshot has)
  double dm_neighbours = 32;
  static void declare(Parameters& p);
  static MapSettings from(const Parameters& p);
};

/// One species to map: its particles and their smoothing lengths; name GAS or DM.
struct MapLayer {
  std::string name;
  std::vector<uint32_t> which;
  std::vector<double> h;
};

/// The layers `species` asks for (auto: gas and dark matter, or whichever the snapshot
/// has, and says so); InputError naming `path` when a species asked for is absent.
std::vector<MapLayer> map_layers(const ParticleStore& p, const std::string& path, std::string species,
                                 double dm_neighbours);

/// Smoothing lengths for the listed particles from the SPH density solver, with
/// `neighbours` neighbours among the listed particles (for dark matter).
std::vector<double> adaptive_smoothing(const ParticleStore& p, const std::vector<uint32_t>& which, double neighbours);

}  // namespace protogal
