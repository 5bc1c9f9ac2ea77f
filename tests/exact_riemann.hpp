// Exact solution of the 1-D Riemann problem for an ideal gas (Toro 2009, "Riemann Solvers
// and Numerical Methods for Fluid Dynamics", ch. 4): the reference for the shock-tube test.
#pragma once
#include <algorithm>
#include <cmath>

namespace protogal_test {

struct GasState {
  double rho, u, p;
};

class ExactRiemann {
 public:
  ExactRiemann(GasState left, GasState right, double gamma) : L_(left), R_(right), g_(gamma) {
    cL_ = std::sqrt(g_ * L_.p / L_.rho);
    cR_ = std::sqrt(g_ * R_.p / R_.rho);
    // Newton-Raphson on f_L(p) + f_R(p) + (u_R - u_L) = 0 (Toro eq. 4.5), from the PVRS guess.
    double p = std::max(1e-10, 0.5 * (L_.p + R_.p) - 0.125 * (R_.u - L_.u) * (L_.rho + R_.rho) * (cL_ + cR_));
    for (int it = 0; it < 100; ++it) {
      double fl, dfl, fr, dfr;
      branch(p, L_, cL_, fl, dfl);
      branch(p, R_, cR_, fr, dfr);
      const double dp = (fl + fr + R_.u - L_.u) / (dfl + dfr);
      p = std::max(1e-12, p - dp);
      if (std::fabs(dp) < 1e-14 * p) break;
    }
    double fl, dfl, fr, dfr;
    branch(p, L_, cL_, fl, dfl);
    branch(p, R_, cR_, fr, dfr);
    p_star_ = p;
    u_star_ = 0.5 * (L_.u + R_.u) + 0.5 * (fr - fl);
  }

  double p_star() const { return p_star_; }
  double u_star() const { return u_star_; }

  /// The state at x/t = xi (Toro section 4.5).
  GasState sample(double xi) const {
    const double gm = (g_ - 1) / (g_ + 1);
    if (xi <= u_star_) {
      const GasState& s = L_;
      const double c = cL_;
      if (p_star_ > s.p) {  // left shock
        const double sL = s.u - c * std::sqrt((g_ + 1) / (2 * g_) * p_star_ / s.p + (g_ - 1) / (2 * g_));
        if (xi < sL) return s;
        return {s.rho * (p_star_ / s.p + gm) / (gm * p_star_ / s.p + 1), u_star_, p_star_};
      }
      const double head = s.u - c;
      const double c_star = c * std::pow(p_star_ / s.p, (g_ - 1) / (2 * g_));
      const double tail = u_star_ - c_star;
      if (xi < head) return s;
      if (xi > tail) return {s.rho * std::pow(p_star_ / s.p, 1 / g_), u_star_, p_star_};
      const double f = 2 / (g_ + 1) + gm / c * (s.u - xi);
      return {s.rho * std::pow(f, 2 / (g_ - 1)), 2 / (g_ + 1) * (c + (g_ - 1) / 2 * s.u + xi),
              s.p * std::pow(f, 2 * g_ / (g_ - 1))};
    }
    const GasState& s = R_;
    const double c = cR_;
    if (p_star_ > s.p) {  // right shock
      const double sR = s.u + c * std::sqrt((g_ + 1) / (2 * g_) * p_star_ / s.p + (g_ - 1) / (2 * g_));
      if (xi > sR) return s;
      return {s.rho * (p_star_ / s.p + gm) / (gm * p_star_ / s.p + 1), u_star_, p_star_};
    }
    const double head = s.u + c;
    const double c_star = c * std::pow(p_star_ / s.p, (g_ - 1) / (2 * g_));
    const double tail = u_star_ + c_star;
    if (xi > head) return s;
    if (xi < tail) return {s.rho * std::pow(p_star_ / s.p, 1 / g_), u_star_, p_star_};
    const double f = 2 / (g_ + 1) - gm / c * (s.u - xi);
    return {s.rho * std::pow(f, 2 / (g_ - 1)), 2 / (g_ + 1) * (-c + (g_ - 1) / 2 * s.u + xi),
            s.p * std::pow(f, 2 * g_ / (g_ - 1))};
  }

 private:
  /// Toro eqs. 4.6-4.7 and their derivative.
  void branch(double p, const GasState& s, double c, double& f, double& df) const {
    if (p > s.p) {
      const double A = 2 / ((g_ + 1) * s.rho), B = (g_ - 1) / (g_ + 1) * s.p;
      const double q = std::sqrt(A / (p + B));
      f = (p - s.p) * q;
      df = q * (1 - 0.5 * (p - s.p) / (B + p));
    } else {
      f = 2 * c / (g_ - 1) * (std::pow(p / s.p, (g_ - 1) / (2 * g_)) - 1);
      df = 1 / (s.rho * c) * std::pow(p / s.p, -(g_ + 1) / (2 * g_));
    }
  }

  GasState L_, R_;
  double g_, cL_, cR_, p_star_ = 0, u_star_ = 0;
};

}  // namespace protogal_test
