#include "king.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_sf_erf.h>

#include <cmath>
#include <stdexcept>

#include "error.hpp"
#include "log.hpp"
#include "placement.hpp"

namespace protogal {

namespace {

constexpr double kSqrtHalfPi = 1.2533141373155002512;  // sqrt(pi/2)

/// integral_0^x t^2 e^{-t^2/2} dt and integral_0^x t^4 e^{-t^2/2} dt, closed forms.
double gauss_moment2(double x) { return kSqrtHalfPi * std::erf(x / M_SQRT2) - x * std::exp(-0.5 * x * x); }
double gauss_moment4(double x) { return 3 * gauss_moment2(x) - x * x * x * std::exp(-0.5 * x * x); }

/// Gauss-Legendre quadrature of t^p (e^{W - t^2/2} - 1) on [0, x]; used for small W,
/// where the closed forms lose digits to cancellation.
double df_moment_quadrature(double x, double W, int p) {
  static gsl_integration_glfixed_table* table = gsl_integration_glfixed_table_alloc(24);
  struct Ctx { double W; int p; } ctx{W, p};
  gsl_function f;
  f.function = [](double t, void* c) {
    const auto* k = static_cast<Ctx*>(c);
    return std::pow(t, k->p) * std::expm1(k->W - 0.5 * t * t);
  };
  f.params = &ctx;
  return gsl_integration_glfixed(&f, 0.0, x, table);
}

/// integral_0^x t^4 (e^{W - t^2/2} - 1) dt: proportional to the kinetic-energy density.
double king_v2_moment(double W) {
  if (W <= 0) return 0;
  const double a = std::sqrt(2 * W);
  if (W < 1.0) return df_moment_quadrature(a, W, 4);
  return std::exp(W) * gauss_moment4(a) - std::pow(a, 5) / 5;
}

struct OdeCtx {
  double norm;  // king_density_shape(W0)
};

int king_rhs(double x, const double y[], double dydx[], void* params) {
  const auto* c = static_cast<OdeCtx*>(params);
  // y = {W, W', I_W, I_K}: I_W = int (-x^2 W') rho x dx, I_K = int v2moment x^2 dx (docs/physics.md#king-models virial check).
  const double rho = king_density_shape(y[0]) / c->norm;
  dydx[0] = y[1];
  dydx[1] = -9.0 * rho - 2.0 * y[1] / x;
  dydx[2] = (-x * x * y[1]) * rho * x;
  dydx[3] = king_v2_moment(y[0]) / c->norm * x * x;
  return GSL_SUCCESS;
}

}  // namespace

double king_density_shape(double W) {
  if (W <= 0) return 0;
  const double a = std::sqrt(2 * W);
  if (W < 1.0) return df_moment_quadrature(a, W, 2);
  return std::exp(W) * gauss_moment2(a) - a * a * a / 3;
}

double king_speed_cumulative(double x, double W) {
  if (W <= 0 || x <= 0) return 0;
  if (W < 1.0) return df_moment_quadrature(x, W, 2);
  return std::exp(W) * gauss_moment2(x) - x * x * x / 3;
}

KingModel::KingModel(double W0) : W0_(W0) {
  if (!(W0 > 0 && W0 <= 20)) throw InputError(log::format("King model: W0 = %g outside 0 < W0 <= 20", W0));
  OdeCtx ctx{king_density_shape(W0)};
  gsl_odeiv2_system sys{king_rhs, nullptr, 4, &ctx};
  gsl_odeiv2_driver* drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-8, 1e-13, 1e-13);
  // Series start: W = W0 - 1.5 x^2 near the centre.
  double x = 1e-5;
  double y[4] = {W0 - 1.5 * x * x, -3 * x, 0, 0};
  x_ = {0.0};
  W_ = {W0};
  m_ = {0.0};  // enclosed mass in units of r0 sigma^2 / G: -x^2 W'(x)
  std::vector<double> IW = {0}, IK = {0};
  double dx = 1e-3;
  while (true) {
    double xs = x, ys[4] = {y[0], y[1], y[2], y[3]};
    const double xn = x + dx;
    if (gsl_odeiv2_driver_apply(drv, &x, xn, y) != GSL_SUCCESS) {
      gsl_odeiv2_driver_free(drv);
      throw std::runtime_error("King model: ODE integration failed");
    }
    if (y[0] <= 0) {
      // Bisect for the tidal radius, where W crosses zero.
      double lo = xs, hi = xn;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        double xm = xs, ym[4] = {ys[0], ys[1], ys[2], ys[3]};
        gsl_odeiv2_driver_reset(drv);
        gsl_odeiv2_driver_apply(drv, &xm, mid, ym);
        if (ym[0] > 0) lo = mid; else hi = mid;
      }
      double xm = xs;
      for (int k = 0; k < 4; ++k) y[k] = ys[k];
      gsl_odeiv2_driver_reset(drv);
      gsl_odeiv2_driver_apply(drv, &xm, lo, y);
      x = lo;
      x_.push_back(x); W_.push_back(0.0); IW.push_back(y[2]); IK.push_back(y[3]);
      m_.push_back(-x * x * y[1]);
      break;
    }
    x_.push_back(x); W_.push_back(y[0]); IW.push_back(y[2]); IK.push_back(y[3]);
    m_.push_back(-x * x * y[1]);
    dx = std::min(0.02 * std::max(x, 0.05), 0.05);
    if (x > 1e6) {
      gsl_odeiv2_driver_free(drv);
      throw std::runtime_error("King model: no tidal radius found");
    }
  }
  gsl_odeiv2_driver_free(drv);
  const double xt = x_.back();
  const double mu_t = m_.back();
  const double I_W = IW.back(), I_K = IK.back();
  virial_ = I_K / I_W;
  // Scale to G = M = 1, <v^2> = 1 (docs/physics.md#king-models): sigma^2 = mu_t / (9 I_K), r0 = 1/(sigma^2 mu_t).
  const double s2 = mu_t / (9.0 * I_K);
  sigma_ = std::sqrt(s2);
  r0_ = 1.0 / (s2 * mu_t);
  rt_ = r0_ * xt;
  rho0_ = 9.0 * s2 / (4 * M_PI * r0_ * r0_);
  for (auto& m : m_) m /= mu_t;

  acc_ = gsl_interp_accel_alloc();
  W_of_x_ = gsl_interp_alloc(gsl_interp_steffen, x_.size());
  gsl_interp_init(W_of_x_, x_.data(), W_.data(), x_.size());
  m_of_x_ = gsl_interp_alloc(gsl_interp_steffen, x_.size());
  gsl_interp_init(m_of_x_, x_.data(), m_.data(), x_.size());
  // Inverse table: mass is strictly increasing inside r_t.
  for (size_t i = 0; i < m_.size(); ++i)
    if (i == 0 || m_[i] > m_unique_.back()) { m_unique_.push_back(m_[i]); x_unique_.push_back(x_[i]); }
  x_of_m_ = gsl_interp_alloc(gsl_interp_steffen, m_unique_.size());
  gsl_interp_init(x_of_m_, m_unique_.data(), x_unique_.data(), m_unique_.size());
}

KingModel::~KingModel() {
  gsl_interp_free(W_of_x_);
  gsl_interp_free(m_of_x_);
  gsl_interp_free(x_of_m_);
  gsl_interp_accel_free(acc_);
}

double KingModel::mass_within(double r) const {
  const double x = r / r0_;
  if (x <= 0) return 0;
  if (x >= x_.back()) return 1;
  return gsl_interp_eval(m_of_x_, x_.data(), m_.data(), x, nullptr);
}

double KingModel::radius_enclosing(double f) const {
  if (f <= 0) return 0;
  if (f >= 1) return rt_;
  return r0_ * gsl_interp_eval(x_of_m_, m_unique_.data(), x_unique_.data(), f, nullptr);
}

double KingModel::W_at(double r) const {
  const double x = r / r0_;
  if (x >= x_.back()) return 0;
  return std::max(0.0, gsl_interp_eval(W_of_x_, x_.data(), W_.data(), std::max(0.0, x), nullptr));
}

double KingModel::potential(double r) const {
  if (r >= rt_) return -1.0 / r;
  return -1.0 / rt_ - sigma_ * sigma_ * W_at(r);
}

double KingModel::density(double r) const {
  const double W = W_at(r);
  return rho0_ * king_density_shape(W) / king_density_shape(W0_);
}

double KingModel::mean_v2(double r) const {
  const double W = W_at(r);
  if (W <= 0) return 0;
  return sigma_ * sigma_ * king_v2_moment(W) / king_density_shape(W);
}

double KingModel::sample_speed(double W, double u) const {
  if (W <= 0) return 0;
  const double vmax = std::sqrt(2 * W);
  const double total = king_speed_cumulative(vmax, W);
  double lo = 0, hi = vmax;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (king_speed_cumulative(mid, W) < u * total) lo = mid; else hi = mid;
  }
  return sigma_ * 0.5 * (lo + hi);
}

void king_declare_params(Parameters& p) {
  p.declare({.section = "King", .key = "W0", .type = ParamType::real, .default_value = "5",
             .doc = "dimensionless central potential Psi(0)/sigma^2 (W0 = 5 gives r_t = 2.18, the paper's model)",
             .min = 0.1, .max = 20.0});
  p.declare({.section = "King", .key = "N", .type = ParamType::integer, .default_value = "4096",
             .doc = "number of particles", .min = 1.0, .max = 2e9});
  p.declare({.section = "King", .key = "seed", .type = ParamType::integer, .default_value = "1",
             .doc = "random seed (velocities; positions too with placement: random)", .min = 0.0});
  p.declare({.section = "King", .key = "placement", .type = ParamType::string, .default_value = "grid",
             .doc = "grid: stretched cubic lattice (quiet start); random: Monte Carlo radii",
             .choices = {"grid", "random"}});
}

Snapshot king_make(const Parameters& prm) {
  const KingModel model(prm.real("King", "W0"));
  const size_t n = static_cast<size_t>(prm.integer("King", "N"));
  Rng rng(static_cast<unsigned long>(prm.integer("King", "seed")));
  auto radius = [&](double q) { return model.radius_enclosing(q); };
  const bool grid = prm.string("King", "placement") == "grid";
  std::vector<Vec3> pos = grid ? place_stretched_grid(n, radius) : place_random(n, radius, rng.get());

  Snapshot snap;
  ParticleStore& p = snap.particles;
  p.resize(n, 0);
  Vec3 vmean = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    p.type[i] = type_dm;
    p.softening_class[i] = type_dm;
    p.id[i] = i + 1;
    p.mass[i] = 1.0 / double(n);
    p.pos[i] = pos[i];
    const double W = model.W_at(pos[i].norm());
    p.vel[i] = model.sample_speed(W, gsl_rng_uniform(rng.get())) * random_direction(rng.get());
    vmean += p.vel[i] / double(n);
  }
  // Centre-of-mass frame. The stretched grid is already centred to within one particle's
  // offset, and shifting it would blur its exact radial ranks, so only random positions move.
  Vec3 xmean = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) xmean += p.pos[i] / double(n);
  for (size_t i = 0; i < n; ++i) {
    p.vel[i] -= vmean;
    if (!grid) p.pos[i] -= xmean;
  }
  snap.header.units.G = 1.0;
  log::info(log::format("King W0 = %g: r_t = %.4f, r_t/r0 = %.3f, sigma = %.4f; %zu particles (%s), "
                        "KS distance of M(<r) = %.2e",
                        model.W0(), model.tidal_radius(), model.concentration_ratio(), model.sigma(), n,
                        grid ? "stretched grid" : "random",
                        ks_distance(p.pos, [&](double r) { return model.mass_within(r); })));
  return snap;
}

ParticleStore king_particles(size_t n, const std::string& placement) {
  Parameters prm;
  king_declare_params(prm);
  prm.set("King", "N", std::to_string(n));
  prm.set("King", "placement", placement);
  prm.resolve();
  return king_make(prm).particles;
}

}  // namespace protogal
