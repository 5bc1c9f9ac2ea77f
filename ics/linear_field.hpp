// A Gaussian random realisation of the linear density field on a periodic FFTW grid, the
// Hoffman & Ribak (1991) constraint on its top-hat-filtered value at the origin, the
// Zel'dovich displacement field and the second-order (2LPT) one
// (docs/physics.md#cdm-proto-galaxy, #periodic-boxes).
//
// Conventions: cell j sits at x = j L / n (the origin is cell 0); delta(x) = sum_k d_k
// e^{ik.x} with <|d_k|^2> = P(k) / L^3. The white noise is drawn serially in real space
// from one seeded GSL generator and transformed with single-threaded FFTW plans made with
// FFTW_ESTIMATE, so a seed gives the same field bit for bit whatever the thread count.
// Lengths in Mpc/h, the field normalised at z = 0.
#pragma once
#include <fftw3.h>

#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include "particles.hpp"
#include "power_spectrum.hpp"

namespace protogal {

/// How the modes are drawn: Gaussian (Rayleigh amplitudes), or with |d_k|^2 = P(k)/L^3
/// exactly and random phases (Angulo & Pontzen 2016); `inverted` flips every phase by pi,
/// the partner of a pair whose mean cancels the leading cosmic variance.
struct FieldRealisation {
  bool fixed_amplitude = false;
  bool inverted = false;
};

class LinearField {
 public:
  /// Unconstrained realisation: n^3 cells (n even), box side L [Mpc/h].
  LinearField(int n, double box, const PowerSpectrum& P, unsigned long seed, FieldRealisation how = {});
  /// A given field on the grid (row-major, index (i n + j) n + k): for tests with known modes.
  LinearField(int n, double box, const PowerSpectrum& P, const std::vector<double>& density);
  ~LinearField();
  LinearField(const LinearField&) = delete;
  LinearField& operator=(const LinearField&) = delete;

  int n() const { return n_; }
  double box() const { return box_; }

  /// The field smoothed with a top hat of radius R, at the origin, from the Fourier modes.
  double filtered_at_origin(double R) const;
  /// Variance of the realised field, sum_k |d_k|^2 (k != 0).
  double variance() const;
  /// The expected variance of the filtered field over the grid's modes, sum_k P(k) W^2(kR) / L^3.
  double filtered_variance(double R) const;
  /// Hoffman & Ribak: adds the mean field of the constraint, so the top-hat-filtered value at
  /// the origin becomes `target`; returns the value before.
  double constrain_filtered_value(double R, double target);

  /// The field on the grid in real space (row-major, index (i n + j) n + k).
  std::vector<double> density() const;
  /// The top-hat-smoothed field in real space (an independent check of the constraint).
  std::vector<double> filtered_density(double R) const;
  /// Zel'dovich displacement s with div s = -delta, on the grid (Mpc/h), one array per axis;
  /// with `shift`, at the grid points moved by it (a phase in Fourier space, exact for the
  /// grid's modes: the gas lattice sits half a cell from the dark matter's).
  std::array<std::vector<double>, 3> displacement(const Vec3& shift = Vec3::Zero()) const;
  /// The second-order displacement grad phi2, with lap phi2 = sum_{i<j} (phi_,ii phi_,jj -
  /// phi_,ij^2) and lap phi = delta (Scoccimarro 1998): x = q + D1 s + D2 grad phi2 with
  /// D2 ~ -3/7 D1^2 (the caller's factor).
  std::array<std::vector<double>, 3> second_order_displacement(const Vec3& shift = Vec3::Zero()) const;

  /// Spherically averaged power of the realisation in `bins` logarithmic k bins between
  /// the fundamental and the Nyquist frequency: k, measured P, mean of the input P over
  /// the same modes, and the number of independent modes.
  struct PowerBin {
    double k = 0, measured = 0, expected = 0;
    uint64_t modes = 0;
  };
  std::vector<PowerBin> measure_power(int bins) const;

  /// Trilinear (cloud-in-cell) interpolation of a grid field at position x [Mpc/h], periodic.
  double interpolate(const std::vector<double>& field, const Vec3& x) const;

 private:
  size_t k_index(int i, int j, int l) const { return (size_t(i) * n_ + j) * (n_ / 2 + 1) + l; }
  double k_component(int i) const;  ///< wavenumber of index i along one axis (0 at Nyquist for derivatives)
  double k_wave(int i) const;       ///< the same, keeping the Nyquist frequency
  /// Calls f(i, j, l, k, weight) for every stored mode; weight counts the mode and its
  /// Hermitian partner (1 on the l = 0 and l = n/2 planes, 2 elsewhere).
  template <class F>
  void for_each_mode(F&& f) const;
  std::vector<double> to_real(const std::vector<std::complex<double>>& modes) const;
  /// The modes of a real grid field, in this class's normalisation.
  std::vector<std::complex<double>> to_modes(const std::vector<double>& field) const;
  /// i k m_k / k^2 at the grid moved by `shift`, in real space, per axis.
  std::array<std::vector<double>, 3> gradient_of_inverse_laplacian(const std::vector<std::complex<double>>& m,
                                                                    const Vec3& shift) const;

  int n_;
  double box_;
  const PowerSpectrum& P_;
  std::vector<std::complex<double>> modes_;
  fftw_plan c2r_ = nullptr;
  mutable std::vector<std::complex<double>> work_k_;
  mutable std::vector<double> work_x_;
};

}  // namespace protogal
