// Energy diffusion and conservation statistics (paper Sect. 4.1, Table 1; docs/physics.md#king-models).
//
// Each particle's specific energy E_i = v_i^2/2 + Phi_i in the (nearly static) total
// potential changes by relative amounts delta_i = (E_i(t) - E_i(t0)) / E_i(t0) through
// two-body relaxation and force errors; their spread S grows as a random walk, S^2 = D t.
#pragma once
#include <string>
#include <vector>

#include "csv.hpp"
#include "snapshot.hpp"

namespace protogal {

/// Specific energy v^2/2 + Phi of every particle (needs the snapshot's Potential).
std::vector<double> specific_energies(const ParticleStore& p);

struct DiffusionPoint {
  double time = 0;  ///< time since the reference snapshot
  double S = 0;     ///< standard deviation of delta_i
  double mean = 0;  ///< mean of delta_i
  size_t n = 0;     ///< particles matched by ID
};

/// delta_i statistics between a reference snapshot and a later one (particles matched by
/// ID). `deltas`, if given, receives (E_i(t0), delta_i) per matched particle.
DiffusionPoint energy_diffusion(const Snapshot& ref, const Snapshot& later,
                                std::vector<std::pair<double, double>>* deltas = nullptr);

struct DiffusionFit {
  double D = 0;           ///< least-squares S^2 = D t (through the origin)
  double slope = 0;       ///< least-squares slope of log S against log t
  double slope_error = 0; ///< its standard error
};
DiffusionFit fit_diffusion(const std::vector<DiffusionPoint>& points);

struct ConservationSummary {
  double max_rel_energy = 0;      ///< max |E(t) - E(0)| / |E(0)|, E = E_tot + E_rad when the table has E_rad
  double max_momentum = 0;        ///< max |p(t) - p(0)|
  double max_angular_momentum = 0;
  double max_com_shift = 0;       ///< max |x_cm(t) - x_cm(0)|
  double max_levels = 0;
  double min_step = 0;
  double final_time = 0;
  size_t rows = 0;
};
/// Reads the simulator's statistics table (energy.csv).
ConservationSummary conservation_from_statistics(const CsvTable& stats, const std::string& file);

}  // namespace protogal
