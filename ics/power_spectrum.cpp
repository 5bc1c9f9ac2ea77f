#include "power_spectrum.hpp"

#include <gsl/gsl_integration.h>

#include <cmath>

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

double PowerSpectrum::transfer(double k) const { return table_ ? (*table_)(k) : bbks_transfer(k, gamma_); }

PowerSpectrum PowerSpectrum::bbks(double gamma, double spectral_index, double sigma8) {
  if (!(gamma > 0)) throw InputError("BBKS shape parameter Gamma must be > 0");
  PowerSpectrum P;
  P.gamma_ = gamma;
  P.n_ = spectral_index;
  P.normalise(sigma8);
  return P;
}

PowerSpectrum PowerSpectrum::tabulated(const TransferTable& table, double spectral_index, double sigma8) {
  PowerSpectrum P;
  P.table_ = std::make_shared<TransferTable>(table);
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
  gsl_integration_qag(&F, std::log(1e-6), std::log(1e4 / R), 0, 1e-10, 4000, GSL_INTEG_GAUSS61, ws.get(), &result,
                      &err);
  return std::sqrt(result / (2 * M_PI * M_PI));
}

void PowerSpectrum::normalise(double sigma8) {
  if (!(sigma8 > 0)) throw InputError("sigma_8 must be > 0");
  amplitude_ = 1;
  const double s = sigma(8.0);
  amplitude_ = sigma8 * sigma8 / (s * s);
}

}  // namespace protogal
