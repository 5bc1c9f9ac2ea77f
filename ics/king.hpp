// King (1966) models: the lowered isothermal sphere, scaled to G = M = 1 with mass-weighted
// <v^2> = 1 (so E = -1/2 and the virial radius is 1; docs/physics.md#king-models).
//
// Dimensionless form: W = Psi/sigma^2, x = r/r0 with r0^2 = 9 sigma^2/(4 pi G rho0);
// (1/x^2) d/dx (x^2 dW/dx) = -9 rho(W)/rho(W0), solved outward with GSL from W(0) = W0
// until W = 0 at the tidal radius.
#pragma once
#include <gsl/gsl_interp.h>
#include <gsl/gsl_spline.h>

#include <memory>
#include <vector>

#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

class KingModel {
 public:
  explicit KingModel(double W0);
  ~KingModel();
  KingModel(const KingModel&) = delete;
  KingModel& operator=(const KingModel&) = delete;

  double W0() const { return W0_; }
  double sigma() const { return sigma_; }          ///< velocity-scale parameter of the DF
  double king_radius() const { return r0_; }       ///< r0
  double tidal_radius() const { return rt_; }      ///< r_t
  double concentration_ratio() const { return rt_ / r0_; }
  /// 2K/|W| of the model from quadrature (1 for an exact solution).
  double virial_ratio() const { return virial_; }

  double mass_within(double r) const;              ///< M(<r), total 1
  double radius_enclosing(double fraction) const;  ///< inverse of mass_within
  double W_at(double r) const;                     ///< Psi/sigma^2, 0 beyond r_t
  double potential(double r) const;                ///< Phi(r) with Phi(inf) = 0
  double density(double r) const;
  double mean_v2(double r) const;                  ///< local <v^2> (3-D)
  /// Speed with cumulative probability u at dimensionless potential W (inverse of F(v|W)).
  double sample_speed(double W, double u) const;

 private:
  double W0_, sigma_ = 0, r0_ = 0, rt_ = 0, virial_ = 0, rho0_ = 0;
  std::vector<double> x_, W_, m_;  // dimensionless profile: x, W, enclosed mass (normalised)
  gsl_interp* W_of_x_ = nullptr;
  gsl_interp* m_of_x_ = nullptr;
  gsl_interp* x_of_m_ = nullptr;
  gsl_interp_accel* acc_ = nullptr;
  std::vector<double> m_unique_, x_unique_;
};

/// Density of the King DF relative to rho_1: G(sqrt(2W); W) (docs/physics.md#king-models).
double king_density_shape(double W);
/// Unnormalised cumulative speed distribution G(x; W), x = v/sigma.
double king_speed_cumulative(double x, double W);

void king_declare_params(Parameters& p);
Snapshot king_make(const Parameters& p);
/// The particles of a King model with the default parameters but N and King:placement
/// (tests and benchmarks).
ParticleStore king_particles(size_t n, const std::string& placement = "random");

}  // namespace protogal
