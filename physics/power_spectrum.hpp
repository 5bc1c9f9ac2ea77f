// The linear matter power spectrum at z = 0: P(k) = A k^n T(k)^2, with the BBKS transfer
// function (Bardeen et al. 1986, ApJ 304, 15; docs/physics.md#cdm-proto-galaxy), the
// Eisenstein & Hu (1998, ApJ 496, 605) fits with or without baryon oscillations
// (docs/physics.md#periodic-boxes), or a tabulated T(k) read by path (e.g. CAMB or CLASS
// output), normalised to sigma_8 by GSL quadrature.
// Units: k in h/Mpc, P in (Mpc/h)^3, radii in Mpc/h.
#pragma once
#include <gsl/gsl_spline.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace protogal {

/// Fourier transform of the top hat of unit radius, 3 (sin x - x cos x) / x^3.
double top_hat_window(double x);

/// BBKS transfer function with shape parameter Gamma (q = k / Gamma, k in h/Mpc).
double bbks_transfer(double k, double gamma);

/// T(k) from a text file: column 1 k [h/Mpc], column `column` (1-based, >= 2) T(k) in any
/// normalisation ('#' comments); log-log cubic spline (GSL), normalised to T -> 1 at the
/// smallest k; power-law continuation beyond the ends.
class TransferTable {
 public:
  TransferTable(const std::string& path, int column = 2);
  double operator()(double k) const;

 private:
  std::vector<double> logk_, logT_;
  std::shared_ptr<gsl_spline> spline_;
  std::shared_ptr<gsl_interp_accel> accel_;
};

/// Eisenstein & Hu (1998) transfer function of cold dark matter and baryons: the full fit
/// (Sect. 3, with the acoustic oscillations) or the no-wiggle shape (Sect. 4.2, eqs. 26-31).
/// k in h/Mpc; CMB temperature 2.728 K as in the paper.
class EisensteinHu {
 public:
  EisensteinHu(double omega_matter, double omega_baryon, double h, bool wiggles);
  double operator()(double k) const;
  /// Sound horizon at the drag epoch, Mpc/h (eq. 6; eq. 26 for the no-wiggle fit).
  double sound_horizon() const { return s_ * h_; }

 private:
  double full(double k_mpc) const;
  double no_wiggle(double k_mpc) const;
  bool wiggles_;
  double h_, om_hh_, fb_, fc_, theta_;
  double k_eq_ = 0, s_ = 0, k_silk_ = 0, alpha_c_ = 0, beta_c_ = 0, alpha_b_ = 0, beta_b_ = 0, beta_node_ = 0;
  double alpha_gamma_ = 0;
};

class PowerSpectrum {
 public:
  /// BBKS with Gamma = shape parameter (Omega0 h for the 1997-era setup).
  static PowerSpectrum bbks(double gamma, double spectral_index, double sigma8);
  static PowerSpectrum tabulated(const TransferTable& table, double spectral_index, double sigma8);
  static PowerSpectrum eisenstein_hu(const EisensteinHu& fit, double spectral_index, double sigma8);

  double operator()(double k) const { return amplitude_ * std::pow(k, n_) * T2(k); }
  double transfer(double k) const { return transfer_(k); }
  /// rms of the linear density contrast in a top hat of radius R [Mpc/h] at z = 0.
  double sigma(double R) const;
  double amplitude() const { return amplitude_; }

 private:
  double T2(double k) const {
    const double t = transfer(k);
    return t * t;
  }
  void normalise(double sigma8);

  double n_ = 1, amplitude_ = 1;
  std::function<double(double)> transfer_;
};

}  // namespace protogal
