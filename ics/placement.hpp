// Particle placements shared by the spherical models (King, Evrard, rotating sphere).
//
// Stretched grid (paper Sect. 4; docs/physics.md#king-models): a cubic lattice cut to the unit sphere,
// each point moved radially so that the mass it encloses follows the model. We take the
// n lattice points closest to the centre, rank them by radius, and give the k-th the
// radius enclosing the mass fraction (k + 1/2)/n, which is the s^3 rule made exact for a
// finite lattice. Random placement draws the mass fraction uniformly instead.
#pragma once
#include <gsl/gsl_rng.h>

#include <functional>
#include <vector>

#include "particles.hpp"

namespace protogal {

/// Radius (model units) enclosing mass fraction q in (0, 1).
using RadiusOfMassFraction = std::function<double(double q)>;

std::vector<Vec3> place_stretched_grid(size_t n, const RadiusOfMassFraction& radius);
/// The n points of a simple cubic lattice of spacing (4 pi R^3 / (3 n))^(1/3) closest to
/// the centre (ties broken by lattice index), the lattice shifted by `offset` spacings
/// along each axis: the lattice cut to a sphere of radius ~R with exactly n points, each
/// standing for one cell of volume 4 pi R^3 / (3 n).
std::vector<Vec3> place_lattice_sphere(size_t n, double R, double offset);

std::vector<Vec3> place_random(size_t n, const RadiusOfMassFraction& radius, gsl_rng* rng);

/// Uniformly distributed unit vector.
Vec3 random_direction(gsl_rng* rng);

/// Kolmogorov-Smirnov distance between the particles' radii (equal masses) and a model's
/// enclosed-mass fraction `cdf(r)`.
double ks_distance(const std::vector<Vec3>& pos, const std::function<double(double r)>& cdf);

/// Owns a GSL Mersenne-Twister generator seeded with `seed` (reproducible, serial).
struct Rng {
  explicit Rng(unsigned long seed);
  ~Rng();
  Rng(const Rng&) = delete;
  Rng& operator=(const Rng&) = delete;
  gsl_rng* get() const { return rng; }
  gsl_rng* rng;
};

}  // namespace protogal
