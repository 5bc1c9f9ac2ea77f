#include "power_spectrum.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <stdexcept>

#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"

namespace protogal {

double top_hat_window(double x) {
  if (x < 1e-3) return 1 - x * x / 10;  // series: the closed form loses all digits here
  return 3 * (std::sin(x) - x * std::cos(x)) / (x * x * x);
}

double bbks_transfer(double k, double gamma) {
  const double q = k / gamma;
  if (q <= 0) return 1;
  const double p = 1 + 3.89 * q + std::pow(16.1 * q, 2) + std::pow(5.46 * q, 3) + std::pow(6.71 * q, 4);
  return std::log(1 + 2.34 * q) / (2.34 * q) * std::pow(p, -0.25);
}

TransferTable::TransferTable(const std::string& path, int column) {
  if (column < 2) throw InputError("transfer function table '" + path + "': the T(k) column must be 2 or later");
  for (const NumberRow& r : read_number_rows(path, "transfer function table")) {
    const auto& v = r.values;
    if (int(v.size()) < column)
      throw InputError(log::format("'%s':%d: expected at least %d numbers (k [h/Mpc] and T(k))", path.c_str(), r.line,
                                   column));
    if (!(v[0] > 0) || !(v[column - 1] > 0))
      throw InputError(log::format("'%s':%d: k and T(k) must be positive", path.c_str(), r.line));
    if (!logk_.empty() && std::log(v[0]) <= logk_.back())
      throw InputError(log::format("'%s':%d: k must increase down the file", path.c_str(), r.line));
    logk_.push_back(std::log(v[0]));
    logT_.push_back(std::log(v[column - 1]));
  }
  if (logk_.size() < 4) throw InputError("transfer function table '" + path + "': needs at least 4 rows");
  const double t0 = logT_.front();
  for (double& t : logT_) t -= t0;
  spline_.reset(gsl_spline_alloc(gsl_interp_cspline, logk_.size()), gsl_spline_free);
  accel_.reset(gsl_interp_accel_alloc(), gsl_interp_accel_free);
  gsl_spline_init(spline_.get(), logk_.data(), logT_.data(), logk_.size());
}

double TransferTable::operator()(double k) const {
  const double lk = std::log(k);
  const size_t n = logk_.size();
  if (lk <= logk_.front()) return 1;
  if (lk >= logk_.back()) {
    const double slope = (logT_[n - 1] - logT_[n - 2]) / (logk_[n - 1] - logk_[n - 2]);
    return std::exp(logT_[n - 1] + slope * (lk - logk_[n - 1]));
  }
  return std::exp(gsl_spline_eval(spline_.get(), lk, accel_.get()));
}

EisensteinHu::EisensteinHu(double omega_matter, double omega_baryon, double h, bool wiggles)
    : wiggles_(wiggles), h_(h), om_hh_(omega_matter * h * h), fb_(omega_baryon / omega_matter),
      fc_(1 - omega_baryon / omega_matter), theta_(2.728 / 2.7) {
  if (!(omega_matter > 0) || omega_baryon < 0 || omega_baryon >= omega_matter || !(h > 0))
    throw InputError(log::format("Eisenstein & Hu transfer function: need 0 <= Omega_b (%g) < Omega_m (%g) and h > 0",
                                 omega_baryon, omega_matter));
  const double ob_hh = omega_baryon * h * h, t2 = theta_ * theta_, t4 = t2 * t2;
  if (!wiggles) {
    s_ = 44.5 * std::log(9.83 / om_hh_) / std::sqrt(1 + 10 * std::pow(ob_hh, 0.75));  // eq. 26, Mpc
    alpha_gamma_ = 1 - 0.328 * std::log(431 * om_hh_) * fb_ + 0.38 * std::log(22.3 * om_hh_) * fb_ * fb_;  // eq. 31
    return;
  }
  if (!(omega_baryon > 0)) throw InputError("Eisenstein & Hu transfer function with wiggles: need Omega_b > 0");
  const double z_eq = 2.50e4 * om_hh_ / t4;  // eq. 2
  k_eq_ = 7.46e-2 * om_hh_ / t2;             // eq. 3, 1/Mpc
  const double b1 = 0.313 * std::pow(om_hh_, -0.419) * (1 + 0.607 * std::pow(om_hh_, 0.674));  // eq. 4
  const double b2 = 0.238 * std::pow(om_hh_, 0.223);
  const double z_d = 1291 * std::pow(om_hh_, 0.251) / (1 + 0.659 * std::pow(om_hh_, 0.828)) * (1 + b1 * std::pow(ob_hh, b2));
  const double R_d = 31.5 * ob_hh / t4 * (1e3 / z_d), R_eq = 31.5 * ob_hh / t4 * (1e3 / z_eq);  // eq. 5
  s_ = 2 / (3 * k_eq_) * std::sqrt(6 / R_eq) *
       std::log((std::sqrt(1 + R_d) + std::sqrt(R_d + R_eq)) / (1 + std::sqrt(R_eq)));  // eq. 6
  k_silk_ = 1.6 * std::pow(ob_hh, 0.52) * std::pow(om_hh_, 0.73) * (1 + std::pow(10.4 * om_hh_, -0.95));  // eq. 7
  const double a1 = std::pow(46.9 * om_hh_, 0.670) * (1 + std::pow(32.1 * om_hh_, -0.532));  // eq. 11
  const double a2 = std::pow(12.0 * om_hh_, 0.424) * (1 + std::pow(45.0 * om_hh_, -0.582));
  alpha_c_ = std::pow(a1, -fb_) * std::pow(a2, -fb_ * fb_ * fb_);
  const double bb1 = 0.944 / (1 + std::pow(458 * om_hh_, -0.708));  // eq. 12
  const double bb2 = std::pow(0.395 * om_hh_, -0.0266);
  beta_c_ = 1 / (1 + bb1 * (std::pow(fc_, bb2) - 1));
  const double y = (1 + z_eq) / (1 + z_d);  // eq. 15
  const double G = y * (-6 * std::sqrt(1 + y) + (2 + 3 * y) * std::log((std::sqrt(1 + y) + 1) / (std::sqrt(1 + y) - 1)));
  alpha_b_ = 2.07 * k_eq_ * s_ * std::pow(1 + R_d, -0.75) * G;  // eq. 14
  beta_node_ = 8.41 * std::pow(om_hh_, 0.435);                  // eq. 23
  beta_b_ = 0.5 + fb_ + (3 - 2 * fb_) * std::sqrt(std::pow(17.2 * om_hh_, 2) + 1);  // eq. 24
}

namespace {

/// The pressureless T_0(k, alpha_c, beta_c) of eqs. 19-20 (q from eq. 10).
double eh_t0(double q, double alpha, double beta) {
  const double L = std::log(M_E + 1.8 * beta * q);
  const double C = 14.2 / alpha + 386 / (1 + 69.9 * std::pow(q, 1.08));
  return L / (L + C * q * q);
}

}  // namespace

double EisensteinHu::full(double k) const {
  const double q = k / (13.41 * k_eq_);  // eq. 10
  const double ks = k * s_;
  const double f = 1 / (1 + std::pow(ks / 5.4, 4));  // eq. 18
  const double Tc = f * eh_t0(q, 1, beta_c_) + (1 - f) * eh_t0(q, alpha_c_, beta_c_);  // eq. 17
  const double s_tilde = s_ / std::cbrt(1 + std::pow(beta_node_ / ks, 3));          // eq. 22
  const double x = k * s_tilde;
  const double j0 = x < 1e-6 ? 1 - x * x / 6 : std::sin(x) / x;
  const double Tb = (eh_t0(q, 1, 1) / (1 + std::pow(ks / 5.2, 2)) +
                     alpha_b_ / (1 + std::pow(beta_b_ / ks, 3)) * std::exp(-std::pow(k / k_silk_, 1.4))) *
                    j0;  // eq. 21
  return fb_ * Tb + fc_ * Tc;  // eq. 16
}

double EisensteinHu::no_wiggle(double k) const {
  const double gamma_eff = om_hh_ / h_ * (alpha_gamma_ + (1 - alpha_gamma_) / (1 + std::pow(0.43 * k * s_, 4)));  // eq. 30
  const double q = k / h_ * theta_ * theta_ / gamma_eff;  // eq. 28
  const double L = std::log(2 * M_E + 1.8 * q), C = 14.2 + 731 / (1 + 62.5 * q);  // eq. 29
  return L / (L + C * q * q);
}

double EisensteinHu::operator()(double k) const {
  if (!(k > 0)) return 1;
  return wiggles_ ? full(k * h_) : no_wiggle(k * h_);
}


PowerSpectrum PowerSpectrum::bbks(double gamma, double spectral_index, double sigma8) {
  if (!(gamma > 0)) throw InputError("BBKS shape parameter Gamma must be > 0");
  PowerSpectrum P;
  P.transfer_ = [gamma](double k) { return bbks_transfer(k, gamma); };
  P.n_ = spectral_index;
  P.normalise(sigma8);
  return P;
}

PowerSpectrum PowerSpectrum::tabulated(const TransferTable& table, double spectral_index, double sigma8) {
  PowerSpectrum P;
  P.transfer_ = [t = std::make_shared<TransferTable>(table)](double k) { return (*t)(k); };
  P.n_ = spectral_index;
  P.normalise(sigma8);
  return P;
}

PowerSpectrum PowerSpectrum::eisenstein_hu(const EisensteinHu& fit, double spectral_index, double sigma8) {
  PowerSpectrum P;
  P.transfer_ = fit;
  P.n_ = spectral_index;
  P.normalise(sigma8);
  return P;
}

double PowerSpectrum::sigma(double R) const {
  // sigma^2 = 1/(2 pi^2) int P W^2 k^3 dln k, from k = 1e-6 h/Mpc to where W^2 has fallen
  // by ~1e-16 (kR = 1e4); the window's oscillations are resolved by adaptive quadrature.
  struct Ctx {
    const PowerSpectrum* P;
    double R;
  } ctx{this, R};
  gsl_function F;
  F.function = [](double lnk, void* p) {
    const auto* c = static_cast<const Ctx*>(p);
    const double k = std::exp(lnk);
    const double w = top_hat_window(k * c->R);
    return (*c->P)(k) * w * w * k * k * k;
  };
  F.params = &ctx;
  std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> ws(
      gsl_integration_workspace_alloc(4000), gsl_integration_workspace_free);
  double result = 0, err = 0;
  // GSL's handler would abort; its status is checked here instead.
  gsl_error_handler_t* handler = gsl_set_error_handler_off();
  const double lo = std::log(1e-6), hi = std::log(1e4 / R);
  int status = gsl_integration_qag(&F, lo, hi, 0, 1e-10, 4000, GSL_INTEG_GAUSS61, ws.get(), &result, &err);
  if (status) {
    // Small radii reach far into the window's dense oscillations, where rounding stops the
    // one adaptive integral: sum pieces of ln 2 in ln k, each to 1e-10 of the total so far.
    result = 0;
    status = 0;
    double total_err = 0;
    for (double a = lo; a < hi && !status; a += std::log(2.0)) {
      const double b = std::min(hi, a + std::log(2.0));
      double piece = 0, piece_err = 0;
      const int st = gsl_integration_qag(&F, a, b, 0, 1e-10, 4000, GSL_INTEG_GAUSS61, ws.get(), &piece, &piece_err);
      if (st && st != GSL_EROUND) status = st;
      result += piece;
      total_err += piece_err;
    }
    if (!status && total_err > 1e-8 * std::fabs(result)) status = GSL_EROUND;
  }
  gsl_set_error_handler(handler);
  if (status)
    throw std::runtime_error(log::format("sigma(R = %g Mpc/h): the quadrature failed (%s)", R, gsl_strerror(status)));
  return std::sqrt(result / (2 * M_PI * M_PI));
}

void PowerSpectrum::normalise(double sigma8) {
  if (!(sigma8 > 0)) throw InputError("sigma_8 must be > 0");
  amplitude_ = 1;
  const double s = sigma(8.0);
  amplitude_ = sigma8 * sigma8 / (s * s);
}

}  // namespace protogal
