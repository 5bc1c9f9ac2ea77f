// Global conserved quantities and the statistics file (energy.csv).
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "cosmology.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "processes.hpp"
#include "units.hpp"

namespace protogal {

struct GlobalStats {
  double kinetic = 0, potential = 0;  ///< potential = 1/2 sum m phi
  double thermal = 0;                 ///< sum m u over the gas
  double radiated = 0;                ///< energy radiated by cooling so far (E_tot + radiated is conserved)
  Vec3 momentum = Vec3::Zero(), angular_momentum = Vec3::Zero(), centre_of_mass = Vec3::Zero();
  double momentum_scale = 0;          ///< sum m |v|: what a momentum error is measured against
  double mass = 0;
  uint64_t n = 0, n_gas = 0;
  int levels = 0;        ///< number of occupied time bins
  double dt_min = 0;     ///< smallest step in use
  double scale_factor = 1;   ///< a (comoving runs)
  double layzer_irvine = 0;  ///< comoving runs: int (2K + W + 3 (gamma-1) U) dln a so far
  double total() const { return kinetic + potential + thermal; }
};

/// Sums over each process's store in its order, then over the processes in rank order: the
/// bits depend on the number of processes (and their domains) only, never on threads or
/// timing; every process gets the same sums. The time-bin figures are left to the caller.
GlobalStats compute_global_stats(const ParticleStore& p, const ProcessGroup& processes);

/// Comoving runs: the energies as physical peculiar ones, K = sum m (w/a)^2 / 2 and
/// W = (1/2 sum m phi_c - Omega0 H0^2/4 sum m |x - x_cm|^2) / a (the second term is the
/// background's potential), which obey d(K + W + U)/dt + H (2K + W + 3 (gamma - 1) U) =
/// -cooling; and the Layzer-Irvine integral of 2K + W + 3 (gamma - 1) U over ln a
/// (trapezoid over full synchronisation points; docs/physics.md#comoving-runs).
struct LayzerIrvine {
  double integral = 0, last_integrand = 0, last_time = 0;
  bool started = false;
  /// Converts `s` at ln a = t, adds the interval since the last call to the integral and
  /// sets s.layzer_irvine.
  /// `vacuum`: an isolated region, whose potential energy takes the uniform background's
  /// potential out; a periodic box's is already that of the density contrast.
  void update(GlobalStats& s, const ParticleStore& p, const ProcessGroup& processes, double t, double a,
              const Background& bg, double gamma, bool vacuum = true);
};

/// A run-time guard on what a run should conserve: E_tot + E_rad (+ E_LI when comoving)
/// and the momentum. Past Statistics:*_warning it warns once; past Statistics:*_limit
/// (0: none) the run stops. Energy errors are relative to |E_tot| at the start (comoving
/// runs: to the largest |E_pot| so far, as E_tot starts near 0); momentum errors to sum m|v|.
/// Runs with merging are exempt from the energy guard (a merge changes the potential energy).
class ConservationGuard {
 public:
  static void declare(Parameters& p);
  /// `warns`: whether this process says so (every process judges the same sums).
  static ConservationGuard from(const Parameters& p, bool check_energy, bool warns = true);
  /// The first call takes the reference. Returns the reason to stop ("" to go on).
  std::string check(const GlobalStats& s, double time, bool comoving);

  /// Its state, for checkpoints.
  double reference_energy = 0, energy_scale = 0;
  Vec3 reference_momentum = Vec3::Zero();
  bool started = false, warned_energy = false, warned_momentum = false;

 private:
  bool check_energy_ = true, warns_ = true;
  double energy_warning_ = 0, energy_limit_ = 0, momentum_warning_ = 0, momentum_limit_ = 0;
};

/// The statistics file: one row per synchronisation point; append-only, and truncated
/// back to a recorded length on restart so a resumed run writes the same rows.
class StatisticsFile {
 public:
  static const std::vector<std::string>& columns();
  /// `cooling` (the cooling function that ran) goes into the header of a new file.
  void open(const std::string& path, const UnitSystem& units, uint64_t resume_bytes, bool resume,
            const std::string& cooling = "none");
  void write(double time, const GlobalStats& s, double wall_seconds);
  uint64_t bytes() const { return bytes_; }

 private:
  std::ofstream out_;
  std::string path_;
  uint64_t bytes_ = 0;
};

}  // namespace protogal
