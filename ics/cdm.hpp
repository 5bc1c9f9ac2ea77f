// A CDM proto-galaxy (paper Sect. 4.4, Katz & Gunn 1991 style; docs/physics.md#cdm-proto-galaxy): a sphere of
// comoving radius R cut from a constrained Gaussian realisation of the linear field, with
// Zel'dovich displacements and velocities at z_start, gas and dark matter on two lattices
// offset by half a cell, and a solid-body rotation that gives spin lambda.
//
// Output units are GADGET's (comoving kpc/h, 1e10 Msun/h, km/s, velocities v_pec/sqrt(a)),
// the sphere centred on the origin, vacuum outside (BoxSize 0).
#pragma once
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

void cdm_declare_params(Parameters& p);
Snapshot cdm_make(const Parameters& p);

/// What cdm_make measured on the way (for its log and the tests).
struct CdmReport {
  double sigma_filter = 0;       ///< sigma_TH(R_f) of the spectrum at z = 0
  double sigma_filter_grid = 0;  ///< the same over the grid's modes
  double filtered_before = 0, filtered_after = 0;  ///< central filtered overdensity at z = 0
  double filter_radius = 0;      ///< Mpc/h
  double growth = 0, growth_rate = 0, hubble = 0;  ///< D(a_i), f(a_i), H(a_i) (internal units)
  double omega = 0, lambda = 0;  ///< added rotation (internal units) and the realised spin
  double sphere_mass = 0, mean_density = 0, radius = 0;  ///< internal units (comoving)
};
Snapshot cdm_make(const Parameters& p, CdmReport& report);

}  // namespace protogal
