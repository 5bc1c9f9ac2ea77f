#include "linear_field.hpp"

#include <gsl/gsl_randist.h>

#include <cmath>
#include <cstring>

#include "error.hpp"
#include "mesh.hpp"
#include "placement.hpp"

namespace protogal {

LinearField::LinearField(int n, double box, const PowerSpectrum& P, unsigned long seed, FieldRealisation how)
    : n_(n), box_(box), P_(P) {
  if (n < 4 || n % 2 != 0) throw InputError("the field grid size must be even and >= 4");
  if (!(box > 0)) throw InputError("the field box side must be > 0");
  const size_t nr = size_t(n) * n * n, nk = size_t(n) * n * (n / 2 + 1);
  modes_.resize(nk);
  work_k_.resize(nk);
  work_x_.resize(nr);
  fftw_plan r2c = fftw_plan_dft_r2c_3d(n, n, n, work_x_.data(), reinterpret_cast<fftw_complex*>(work_k_.data()),
                                       FFTW_ESTIMATE);
  c2r_ = fftw_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(work_k_.data()), work_x_.data(),
                              FFTW_ESTIMATE);
  {  // planning with FFTW_ESTIMATE leaves the arrays alone, so the noise can go in afterwards
    Rng rng(seed);
    for (double& w : work_x_) w = gsl_ran_gaussian_ziggurat(rng.get(), 1.0);
  }
  fftw_execute(r2c);
  fftw_destroy_plan(r2c);
  // <|W_k|^2> = n^3 for unit white noise, so this scaling gives <|d_k|^2> = P(k) / L^3.
  // A fixed amplitude keeps the phase only; the scaling by a real function of |k| keeps the
  // Hermitian pairs on the self-conjugate planes consistent.
  const double volume = box * box * box;
  const double norm = (how.inverted ? -1.0 : 1.0) / std::sqrt(double(nr));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const double kx = k_wave(i), ky = k_wave(j), kz = k_wave(l);
        const double k = std::sqrt(kx * kx + ky * ky + kz * kz);
        const size_t idx = k_index(i, j, l);
        std::complex<double> w = work_k_[idx];
        if (how.fixed_amplitude && std::abs(w) > 0) w *= std::sqrt(double(nr)) / std::abs(w);
        modes_[idx] = k > 0 ? w * (norm * std::sqrt(P(k) / volume)) : 0.0;
      }
}

LinearField::LinearField(int n, double box, const PowerSpectrum& P, const std::vector<double>& density)
    : n_(n), box_(box), P_(P) {
  if (n < 4 || n % 2 != 0) throw InputError("the field grid size must be even and >= 4");
  if (density.size() != size_t(n) * n * n) throw InputError("the density grid does not hold n^3 values");
  work_k_.resize(size_t(n) * n * (n / 2 + 1));
  work_x_.resize(density.size());
  c2r_ = fftw_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(work_k_.data()), work_x_.data(),
                              FFTW_ESTIMATE);
  modes_ = to_modes(density);
}

LinearField::~LinearField() {
  if (c2r_) fftw_destroy_plan(c2r_);
}

double LinearField::k_wave(int i) const {
  const int m = i <= n_ / 2 ? i : i - n_;
  return 2 * M_PI / box_ * m;
}

double LinearField::k_component(int i) const { return i == n_ / 2 ? 0.0 : k_wave(i); }

template <class F>
void LinearField::for_each_mode(F&& f) const {
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j)
      for (int l = 0; l <= n_ / 2; ++l) {
        const double kx = k_wave(i), ky = k_wave(j), kz = k_wave(l);
        const double w = (l == 0 || l == n_ / 2) ? 1.0 : 2.0;
        f(i, j, l, std::sqrt(kx * kx + ky * ky + kz * kz), w);
      }
}

double LinearField::filtered_at_origin(double R) const {
  // On the l = 0 and n/2 planes both members of each Hermitian pair are stored, so the
  // imaginary parts cancel in the sum and the real part is the whole answer.
  double c = 0;
  for_each_mode([&](int i, int j, int l, double k, double w) {
    c += w * modes_[k_index(i, j, l)].real() * top_hat_window(k * R);
  });
  return c;
}

double LinearField::variance() const {
  double s = 0;
  for_each_mode([&](int i, int j, int l, double, double w) { s += w * std::norm(modes_[k_index(i, j, l)]); });
  return s;
}

double LinearField::filtered_variance(double R) const {
  const double volume = box_ * box_ * box_;
  double s = 0;
  for_each_mode([&](int, int, int, double k, double w) {
    if (k > 0) {
      const double win = top_hat_window(k * R);
      s += w * P_(k) * win * win / volume;
    }
  });
  return s;
}

double LinearField::constrain_filtered_value(double R, double target) {
  const double before = filtered_at_origin(R);
  const double var = filtered_variance(R);
  const double volume = box_ * box_ * box_;
  // d_k += <d_k C> / <C^2> (target - C), with <d_k C> = P(k) W(kR) / L^3 for a constraint at the origin.
  const double scale = (target - before) / var;
  for_each_mode([&](int i, int j, int l, double k, double) {
    if (k > 0) modes_[k_index(i, j, l)] += P_(k) * top_hat_window(k * R) / volume * scale;
  });
  return before;
}

std::vector<double> LinearField::to_real(const std::vector<std::complex<double>>& modes) const {
  std::memcpy(work_k_.data(), modes.data(), modes.size() * sizeof(std::complex<double>));
  fftw_execute(c2r_);  // unnormalised backward transform: delta(x) = sum_k d_k e^{ikx}
  return work_x_;
}

std::vector<double> LinearField::density() const { return to_real(modes_); }

std::vector<double> LinearField::filtered_density(double R) const {
  std::vector<std::complex<double>> m(modes_.size());
  for_each_mode([&](int i, int j, int l, double k, double) {
    m[k_index(i, j, l)] = modes_[k_index(i, j, l)] * top_hat_window(k * R);
  });
  return to_real(m);
}

std::vector<std::complex<double>> LinearField::to_modes(const std::vector<double>& field) const {
  std::vector<std::complex<double>> m = mesh_modes(field, n_);
  const double inv = 1.0 / double(field.size());  // delta(x) = sum_k d_k e^{ikx}
  for (auto& c : m) c *= inv;
  m[0] = 0;
  return m;
}

std::array<std::vector<double>, 3> LinearField::gradient_of_inverse_laplacian(
    const std::vector<std::complex<double>>& modes, const Vec3& shift) const {
  std::array<std::vector<double>, 3> s;
  std::vector<std::complex<double>> m(modes.size());
  const std::complex<double> I(0, 1);
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        for (int l = 0; l <= n_ / 2; ++l) {
          const double kx = k_component(i), ky = k_component(j), kz = k_component(l);
          const double k2 = kx * kx + ky * ky + kz * kz;
          const double ka = axis == 0 ? kx : axis == 1 ? ky : kz;
          const size_t idx = k_index(i, j, l);
          const double phase = kx * shift[0] + ky * shift[1] + kz * shift[2];
          const std::complex<double> moved = phase != 0 ? std::polar(1.0, phase) : 1.0;
          m[idx] = k2 > 0 ? I * ka / k2 * modes[idx] * moved : 0.0;  // s_k = i k d_k / k^2
        }
    s[axis] = to_real(m);
  }
  return s;
}

std::array<std::vector<double>, 3> LinearField::displacement(const Vec3& shift) const {
  return gradient_of_inverse_laplacian(modes_, shift);
}

std::array<std::vector<double>, 3> LinearField::second_order_displacement(const Vec3& shift) const {
  // phi_,ab from its modes k_a k_b d_k / k^2 (lap phi = delta); the diagonal keeps the
  // Nyquist frequency, the mixed ones drop it as first derivatives do.
  auto hessian = [&](int a, int b) {
    std::vector<std::complex<double>> m(modes_.size());
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        for (int l = 0; l <= n_ / 2; ++l) {
          const double kw[3] = {k_wave(i), k_wave(j), k_wave(l)};
          const double kc[3] = {k_component(i), k_component(j), k_component(l)};
          const double k2 = kw[0] * kw[0] + kw[1] * kw[1] + kw[2] * kw[2];
          const double kk = a == b ? kw[a] * kw[a] : kc[a] * kc[b];
          const size_t idx = k_index(i, j, l);
          m[idx] = k2 > 0 ? kk / k2 * modes_[idx] : 0.0;
        }
    return to_real(m);
  };
  const auto xx = hessian(0, 0), yy = hessian(1, 1), zz = hessian(2, 2);
  const auto xy = hessian(0, 1), xz = hessian(0, 2), yz = hessian(1, 2);
  std::vector<double> source(xx.size());
  for (size_t c = 0; c < source.size(); ++c)
    source[c] = xx[c] * yy[c] + xx[c] * zz[c] + yy[c] * zz[c] - xy[c] * xy[c] - xz[c] * xz[c] - yz[c] * yz[c];
  // grad phi2 = i k phi2_k with phi2_k = -S_k / k^2: the first-order operator on -S.
  std::vector<std::complex<double>> m = to_modes(source);
  for (auto& c : m) c = -c;
  return gradient_of_inverse_laplacian(m, shift);
}

std::vector<LinearField::PowerBin> LinearField::measure_power(int bins) const {
  const double kf = 2 * M_PI / box_, kny = kf * n_ / 2;
  const double volume = box_ * box_ * box_;
  std::vector<PowerBin> out(bins);
  std::vector<double> ksum(bins, 0);
  for_each_mode([&](int i, int j, int l, double k, double w) {
    if (k < kf * 0.999 || k >= kny) return;
    const int b = std::min(bins - 1, int(bins * std::log(k / kf) / std::log(kny / kf)));
    // Count each Hermitian pair once: on the self-conjugate planes every pair appears twice.
    out[b].measured += w * std::norm(modes_[k_index(i, j, l)]) * volume;
    out[b].expected += w * P_(k);
    ksum[b] += w * k;
    out[b].modes += uint64_t(w);
  });
  for (int b = 0; b < bins; ++b) {
    if (out[b].modes == 0) continue;
    const double m = double(out[b].modes);
    out[b].measured /= m;
    out[b].expected /= m;
    out[b].k = ksum[b] / m;
    out[b].modes /= 2;  // independent complex amplitudes
  }
  return out;
}

double LinearField::interpolate(const std::vector<double>& f, const Vec3& x) const {
  const double cell = box_ / n_;
  int i0[3];
  double w1[3];
  for (int d = 0; d < 3; ++d) {
    const double u = x[d] / cell;
    const double fl = std::floor(u);
    w1[d] = u - fl;
    i0[d] = int(((long long)fl % n_ + n_) % n_);
  }
  double v = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const int i = (i0[0] + a) % n_, j = (i0[1] + b) % n_, k = (i0[2] + c) % n_;
        const double w = (a ? w1[0] : 1 - w1[0]) * (b ? w1[1] : 1 - w1[1]) * (c ? w1[2] : 1 - w1[2]);
        v += w * f[(size_t(i) * n_ + j) * n_ + k];
      }
  return v;
}

}  // namespace protogal
