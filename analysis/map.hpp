// Projected maps (paper Figs. 7-8, 12-14): SPH-kernel-smoothed surface density of gas (its
// own smoothing lengths) and dark matter (smoothing lengths from the simulator's density
// solver with a neighbour number of its own), in three orthogonal views around a centre,
// written as FITS images with a linear WCS (docs/file-formats.md).
#pragma once
#include <array>
#include <string>
#include <vector>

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

/// Smoothing lengths for the listed particles from the SPH density solver, with
/// `neighbours` neighbours among the listed particles (for dark matter).
std::vector<double> adaptive_smoothing(const ParticleStore& p, const std::vector<uint32_t>& which, double neighbours);

}  // namespace protogal
