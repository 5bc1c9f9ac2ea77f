// Global conserved quantities and the statistics file (energy.csv).
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "particles.hpp"
#include "units.hpp"

namespace protogal {

struct GlobalStats {
  double kinetic = 0, potential = 0;  ///< potential = 1/2 sum m phi
  double thermal = 0;                 ///< sum m u over the gas
  double radiated = 0;                ///< energy radiated by cooling so far (E_tot + radiated is conserved)
  Vec3 momentum = Vec3::Zero(), angular_momentum = Vec3::Zero(), centre_of_mass = Vec3::Zero();
  double mass = 0;
  uint64_t n = 0, n_gas = 0;
  int levels = 0;        ///< number of occupied time bins
  double dt_min = 0;     ///< smallest step in use
  double scale_factor = 1;   ///< a (comoving runs)
  double layzer_irvine = 0;  ///< comoving runs: int (2K + W + 3 (gamma-1) U) dln a so far
  double total() const { return kinetic + potential + thermal; }
};

/// Sums in store order, so the result does not depend on the thread count.
GlobalStats compute_global_stats(const ParticleStore& p);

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
