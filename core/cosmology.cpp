#include "cosmology.hpp"

#include <gsl/gsl_integration.h>

#include <cmath>
#include <functional>
#include <memory>

#include "error.hpp"

namespace protogal {

namespace {

/// Adaptive GSL quadrature of f over [lo, hi] to a relative accuracy of 1e-12.
double quad(const std::function<double(double)>& f, double lo, double hi) {
  std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> w(
      gsl_integration_workspace_alloc(1000), gsl_integration_workspace_free);
  gsl_function F;
  F.function = [](double x, void* p) { return (*static_cast<const std::function<double(double)>*>(p))(x); };
  F.params = const_cast<std::function<double(double)>*>(&f);
  double result = 0, err = 0;
  gsl_integration_qags(&F, lo, hi, 0, 1e-12, 1000, w.get(), &result, &err);
  return result;
}

}  // namespace

double hubble_100_internal(const UnitSystem& u) { return 1e7 / constants::Mpc_cm * u.time_s(); }

Background::Background(const Cosmology& c, double H0) : c_(c), H0_(H0) {
  if (!(c.omega0 > 0)) throw InputError("cosmology: Omega0 must be > 0");
  if (!(H0 > 0)) throw InputError("cosmology: H0 must be > 0");
  omega_k_ = 1 - c.omega0 - c.omega_lambda;
  growth_today_ = unnormalised_growth(1.0);
}

double Background::E(double a) const {
  return std::sqrt(c_.omega0 / (a * a * a) + omega_k_ / (a * a) + c_.omega_lambda);
}

double Background::unnormalised_growth(double a) const {
  // D(a) = 5/2 Omega0 E(a) int_0^a da' / (a' E(a'))^3 (growing mode without radiation).
  const double I = quad([this](double x) { return x > 0 ? 1.0 / std::pow(x * E(x), 3) : 0.0; }, 0, a);
  return 2.5 * c_.omega0 * E(a) * I;
}

double Background::growth(double a) const { return unnormalised_growth(a) / growth_today_; }

double Background::growth_rate(double a) const {
  const double I = quad([this](double x) { return x > 0 ? 1.0 / std::pow(x * E(x), 3) : 0.0; }, 0, a);
  const double e2 = E(a) * E(a);
  const double dlnE_dlna = (-3 * c_.omega0 / (a * a * a) - 2 * omega_k_ / (a * a)) / (2 * e2);
  return dlnE_dlna + 1.0 / (a * a * e2 * E(a) * I);
}

double Background::cosmic_time(double a) const {
  return quad([this](double x) { return x > 0 ? 1.0 / (x * hubble(x)) : 0.0; }, 0, a);
}

double Background::mean_matter_density(double G) const { return c_.omega0 * 3 * H0_ * H0_ / (8 * M_PI * G); }

double Background::integrate_ln_a(double ln_a0, double ln_a1, int a_power) const {
  if (ln_a0 == ln_a1) return 0;
  // Steps are short and the integrand smooth: a fixed 10-point Gauss-Legendre rule is exact
  // to rounding for intervals far longer than any time step (tested against the EdS forms).
  static const std::unique_ptr<gsl_integration_glfixed_table, decltype(&gsl_integration_glfixed_table_free)> table(
      gsl_integration_glfixed_table_alloc(10), gsl_integration_glfixed_table_free);
  struct Ctx {
    const Background* bg;
    int power;
  } ctx{this, a_power};
  gsl_function F;
  F.function = [](double t, void* p) {
    const auto* c = static_cast<const Ctx*>(p);
    const double a = std::exp(t);
    return 1.0 / (c->bg->hubble(a) * std::pow(a, c->power));
  };
  F.params = &ctx;
  return gsl_integration_glfixed(&F, ln_a0, ln_a1, table.get());
}

double Background::drift_factor(double l0, double l1) const { return integrate_ln_a(l0, l1, 2); }
double Background::gravity_kick_factor(double l0, double l1) const { return integrate_ln_a(l0, l1, 1); }
double Background::hydro_kick_factor(double l0, double l1) const { return integrate_ln_a(l0, l1, 0); }

}  // namespace protogal
