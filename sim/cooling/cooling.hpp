// The simulator's cooling module: Cooling:* parameters, the unit conversion between the
// run's internal units and the cgs of the tables, and the update of u in every kick
// (docs/physics.md#cooling).
#pragma once
#include <string>

#include "cooling_table.hpp"
#include "frame.hpp"
#include "params.hpp"
#include "units.hpp"

namespace protogal {

/// The simulator's cooling module: parameters, unit conversion and the per-kick update.
class Cooling {
 public:
  static void declare(Parameters& p);
  Cooling(const Parameters& p, const UnitSystem& units, double gamma);

  bool enabled() const { return enabled_; }
  const std::string& description() const { return description_; }
  /// u after `dt` (internal units, dt > 0) at density rho with the hydrodynamic du/dt held
  /// fixed; radiative losses integrated exactly, never below the temperature floor. Comoving
  /// frames add the Compton term at their redshift when Cooling:compton is on.
  double kick(double u, double rho, double dt, double dudt_hydro, const Frame& frame) const;
  /// Temperature [K] of gas with specific internal energy u (internal units).
  double temperature(double u) const;
  /// The cooling time u / |du/dt| (internal units; infinite without cooling).
  double cooling_time(double u, double rho, const Frame& frame) const;
  /// Cooling:timestep_factor: steps limited to this times the cooling time (0: no limit).
  double timestep_factor() const { return timestep_factor_; }

 private:
  bool enabled_ = false;
  std::string description_ = "none";
  CoolingTable table_;
  double u_floor_ = 0;      // internal units
  double timestep_factor_ = 0;
  bool compton_ = false;
  double u_unit_ = 1, rho_unit_ = 1, t_unit_ = 1;  // cgs per internal unit
};

}  // namespace protogal
