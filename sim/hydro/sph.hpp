// Smoothed particle hydrodynamics: the pressure and viscous forces (the density and
// smoothing length are physics/sph_density), in the "grad-h" internal-energy formulation (Springel & Hernquist 2002,
// MNRAS 333, 649; Price 2012, J. Comp. Phys. 231, 759), with the M4 kernel of support 2h
// (Hernquist & Katz 1989) and Monaghan-Gingold artificial viscosity (Monaghan 1992).
//
//   rho_i   = sum_j m_j W(r_ij, h_i),  h_i set by (4 pi / 3) (2 h_i)^3 rho_i = N_ngb m_i
//   Omega_i = 1 + h_i / (3 rho_i) sum_j m_j dW/dh (r_ij, h_i)
//   dv_i/dt = -sum_j m_j [ P_i/(Omega_i rho_i^2) grad W_ij(h_i) + P_j/(Omega_j rho_j^2) grad W_ij(h_j)
//                          + Pi_ij grad Wbar_ij ]
//   du_i/dt = P_i/(Omega_i rho_i^2) sum_j m_j v_ij . grad W_ij(h_i) + 1/2 sum_j m_j Pi_ij v_ij . grad Wbar_ij
//
// Every pair term is antisymmetric, so linear momentum and total energy are conserved to
// rounding by one force evaluation; time integration is the only source of drift.
// Comoving frames (docs/physics.md#comoving-runs): positions, h and rho are comoving, u is
// physical and the velocities are GADGET's w = a^2 dx/dt. Every pair then uses the physical
// relative velocity (w_i - w_j)/a + a H (x_i - x_j); the pressure and viscous terms above
// evaluated with comoving rho and h are exactly dw/dt, and du/dt and div v (physical) carry
// one more factor 1/a. With a = 1, H = 0 the code path is the static one, bit for bit.
#pragma once
#include <cstdint>
#include <vector>

#include "filled_later.hpp"
#include "frame.hpp"
#include "octree.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "sph_density.hpp"

namespace protogal {

/// The Hydro section: the density solver's settings and those of the forces and steps.
struct HydroParams : SphDensityParams {
  double gamma = 5.0 / 3.0;
  double alpha = 1, beta = 2, eta2 = 0.01;
  bool balsara = false;
  double courant = 0.3;              ///< dt_i = courant * 2 h_i / v_sig,i (GADGET CourantFac 0.15)
  bool gather_signal_velocity = false;  ///< v_sig,i over i's own kernel only, not every pair it is in
  int max_level_difference = 2;      ///< time-step limiter: neighbours at most 2^this longer steps

  static void declare(Parameters& p);
  static HydroParams from(const Parameters& p);
};

/// What the force loop reads of each gas particle besides its state, from the equation of
/// state (ideal gas) and the velocity derivatives: made just before a force pass and dropped
/// after it, so that the rest of a step (the gravity walk among it) does not hold them.
/// What the pair loop can find from the state at the cost of a division or a root (1/h, the
/// sound speed) it computes there instead: the terms are held beside everything else at the
/// peak of a step's memory, 8 bytes a gas particle each.
struct SphForceTerms {
  // Made at every force pass and filled at once by update_equation_of_state's threads.
  FilledLater<double> p_over_rho2;  ///< P/(Omega rho^2)
  FilledLater<double> balsara;      ///< Balsara factor; empty when the switch is off (a factor of 1)
  void resize(size_t n, bool balsara_switch);
};

/// The terms of the state's entries [first, first + n) into `terms` (sized to the state),
/// with their div v, |curl v| and grad-h Omega divergence[k], curl[k] and omega[k] for entry
/// first + k.
void update_equation_of_state(const SphState& now, size_t first, size_t n, const double* divergence,
                              const double* curl, const double* omega, const HydroParams& prm, SphForceTerms& terms);
/// The terms of every entry of `now`, whose div v, |curl v| and Omega are the store's.
SphForceTerms equation_of_state(const SphState& now, const ParticleStore& p, const HydroParams& prm);

/// Adds the hydrodynamic acceleration to p.acc and sets du/dt and the signal velocity for
/// the listed gas particles, from the state `now` of all gas particles and their force terms
/// (on several processes, with `trees` holding the ghosts, theirs too). When `pair_counts`
/// is given, (*pair_counts)[a] receives the number of active_gas[a]'s pair neighbours (its
/// cost). When `hydro_acc` is given, (*hydro_acc)[i] receives the hydrodynamic part of the
/// acceleration of each target (comoving runs kick it with a factor of its own).
HydroStats sph_forces(ParticleStore& p, const SphNeighbours& trees, const std::vector<uint32_t>& active_gas,
                      const HydroParams& prm, const Frame& frame, const SphState& now, const SphForceTerms& terms,
                      std::vector<uint32_t>* pair_counts = nullptr, std::vector<Vec3>* hydro_acc = nullptr);

/// Calls visitor.visit(i, list, n) with the indices (SphNeighbours) of the pair neighbours of each
/// listed gas particle i (every j != i with r_ij < max(2 h_i, 2 h_j), the pairs sph_forces
/// sums with the same tree and h), from several threads at once, except in the groups that
/// visitor.skip_group leaves out. Found afresh rather than kept from the force pass: lists
/// of every active particle would be the largest array of a run.
void for_each_pair_list(const ParticleStore& p, const SphNeighbours& trees, const std::vector<uint32_t>& active_gas,
                        const std::vector<double>& h, const PairListVisitor& visitor);

/// The Courant step 2 h_i courant / v_sig,i (v_sig from the last force computation); in
/// comoving runs multiply by a for the physical step.
double sph_courant_timestep(const ParticleStore& p, size_t i, const HydroParams& prm);

}  // namespace protogal
