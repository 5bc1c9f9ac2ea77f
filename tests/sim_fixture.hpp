// Shared set-up of the tests that run the simulator: a fresh folder, the parameters of a
// short run, and one call that starts (or resumes) and runs it quietly.
#pragma once
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cdm.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal_test {

/// An empty folder <tmp>/protogal_test_<group>/<name>.
inline std::string fresh_test_dir(const std::string& group, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("protogal_test_" + group) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Parameters of a short run from `ics` into `out_dir`: N-body units (G = 1), no periodic
/// checkpoints, then the given Section:key=value settings.
inline protogal::Parameters test_run_params(const std::string& ics, const std::string& out_dir, double t_end,
                                            const std::vector<std::pair<std::string, std::string>>& settings) {
  protogal::Parameters p;
  protogal::Simulation::declare(p);
  p.set("InitialConditions", "file", ics);
  p.set("Units", "GravityConstantInternal", "1");
  p.set("TimeIntegration", "time_end", std::to_string(t_end));
  p.set("Output", "directory", out_dir);
  p.set("Restart", "wall_interval_s", "0");
  for (const auto& [name, value] : settings) p.set_override(name + "=" + value);
  p.resolve();
  return p;
}

/// CDM-sphere initial-condition parameters (protogal-ics cdm-sphere) with the given
/// CDM:key = value settings, e.g. {{"N_gas", "500"}, {"grid", "32"}}.
inline protogal::Parameters cdm_params(const std::vector<std::pair<std::string, std::string>>& settings) {
  protogal::Parameters p;
  protogal::cdm_declare_params(p);
  for (const auto& [key, value] : settings) p.set("CDM", key, value);
  p.resolve();
  return p;
}

/// Starts (or resumes) and runs the simulation with log output limited to warnings;
/// returns protogal-sim's exit status (0 finished, 3 stopped with a checkpoint).
inline int run_simulation(const protogal::Parameters& p, bool resume = false) {
  protogal::log::set_level(protogal::log::Level::warn);
  protogal::Simulation sim(p);
  if (resume) sim.resume();
  else sim.start();
  const int rc = sim.run();
  protogal::log::set_level(protogal::log::Level::info);
  return rc;
}

}  // namespace protogal_test
