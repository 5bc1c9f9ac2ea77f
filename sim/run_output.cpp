#include "run_output.hpp"

#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"

namespace protogal {

void RunOutputs::open(const UnitSystem& units, const std::string& cooling, bool merging) {
  if (!active_) return;
  energy_.open(dir_ + "/energy.csv", units, 0, false, cooling);
  const std::string head = csv_header({"one row per step; time in internal units, wall_s in seconds"},
                                      {"step", "time", "dt", "active", "interactions", "wall_s"});
  create_appended_csv(timesteps_, dir_ + "/timesteps.csv", head);
  timesteps_bytes_ = head.size();
  if (!merging) return;
  const std::string mh = csv_header(
      {"gas particle merges: the survivor keeps its ID and absorbs the other; masses before the merge; "
       "internal units (kinetic_to_heat: energy of the relative motion, heat or lost; spin_lost: |L| about the "
       "pair's centre of mass)"},
      {"time", "survivor_id", "absorbed_id", "survivor_mass", "absorbed_mass", "kinetic_to_heat", "spin_lost"});
  create_appended_csv(merges_, dir_ + "/merges.csv", mh);
  merges_bytes_ = mh.size();
}

void RunOutputs::resume(const UnitSystem& units, bool merging, const Lengths& at) {
  if (!active_) return;
  energy_.open(dir_ + "/energy.csv", units, at.energy, true);
  resume_appended_csv(timesteps_, dir_ + "/timesteps.csv", at.timesteps);
  timesteps_bytes_ = at.timesteps;
  if (merging) resume_appended_csv(merges_, dir_ + "/merges.csv", at.merges);
  merges_bytes_ = at.merges;
}

RunOutputs::Lengths RunOutputs::lengths() const { return {energy_.bytes(), timesteps_bytes_, merges_bytes_}; }

void RunOutputs::step(uint64_t step, double time, double dt, size_t active, uint64_t interactions, double wall) {
  if (!active_) return;
  const std::string row = csv_row({double(step), time, dt, double(active), double(interactions), wall});
  timesteps_ << row;
  timesteps_.flush();  // whole rows only: a run killed at any instant leaves no partial line
  timesteps_bytes_ += row.size();
}

void RunOutputs::merges(double time, const std::vector<MergeRecord>& records) {
  if (!active_) return;
  // One write of whole rows (the stream's buffer would otherwise spill part of a line, and a
  // run killed then leaves it half-written).
  std::string rows;
  for (const MergeRecord& r : records)
    rows += csv_row({time, double(r.survivor), double(r.absorbed), r.survivor_mass, r.absorbed_mass,
                     r.kinetic_to_heat, r.spin_lost});
  merges_ << rows;
  merges_.flush();
  merges_bytes_ += rows.size();
}

void RunOutputs::timing(const Timers& tm, double wall, double cpu, const RunCounts& n) const {
  if (!active_) return;
  CsvTable t;
  t.comments = {"where the wall-clock time of this run went (seconds); cpu_s is process CPU time (all threads); "
                "kicks_cooling_s (velocity and internal-energy kicks, radiative cooling included) is part of integrate_s; "
                "times are rank 0's; bytes_sent: what gravity and SPH sent between processes, all of them together; rebalances: "
                "how often the domains were cut afresh; crossers_sent: particles sent to the process whose domain they drifted into; "
                "domains_s: cutting the domains and sending particles to their owners; communication_s: seconds inside the calls between processes, transfers and "
                "waiting for the others, the mean over processes; "
                "imported_particles: the particles of other processes' trees that gravity's walks imported, all processes and steps; "
                "gravity_exchange_cpu_s: CPU seconds of gravity's exchange work (the top leaves and the top tree, the "
                "groups' boxes and the leaves they ask for, imports cut out for others), the mean over processes; merge_rounds: the rounds of exchanges in which the processes paired the gas "
                "that may merge (0 on one process); sph_bytes_sent: the part of bytes_sent that the SPH halo sent (boxes, "
                "ghosts, bins); ghosts_received: the other processes' gas copied into the halos, all processes and "
                "exchanges; sph_exchange_cpu_s: CPU seconds of the halo exchange's own work (the gas near the others' "
                "boxes, the ghosts' tree), the mean over processes",
                log::format("interactions (gravity's, all processes): %llu", static_cast<unsigned long long>(n.interactions))};
  t.columns = {"wall_s", "cpu_s", "tree_s", "gravity_walk_s", "sph_density_s", "sph_force_s", "integrate_s",
               "statistics_s", "io_s", "steps", "woken", "merging_s", "merges", "kicks_cooling_s", "processes",
               "bytes_sent", "rebalances", "communication_s", "imported_particles", "gravity_exchange_cpu_s",
               "crossers_sent", "domains_s", "merge_rounds", "sph_bytes_sent", "ghosts_received", "sph_exchange_cpu_s"};
  t.rows = {{wall, cpu, tm.tree, tm.walk, tm.density, tm.hydro, tm.integrate, tm.stats, tm.io, double(n.steps),
             double(n.woken), tm.merging, double(n.merges), tm.kicks, double(n.processes), double(n.bytes_sent), double(n.rebalances),
             n.communication, double(n.imported_particles), n.exchange_cpu, double(n.crossers_sent), tm.domains,
             double(n.merge_rounds), double(n.sph_bytes_sent), double(n.ghosts_received), n.sph_exchange_cpu}};
  write_csv(dir_ + "/timing.csv", t);
  log::info(log::format("wall %.2f s, cpu %.2f s: tree %.1f%%, gravity walk %.1f%%, SPH density %.1f%%, "
                        "SPH forces %.1f%%, integration %.1f%% (kicks and cooling %.1f%%), merging %.1f%%, I/O %.1f%%",
                        wall, cpu, 100 * tm.tree / wall, 100 * tm.walk / wall, 100 * tm.density / wall,
                        100 * tm.hydro / wall, 100 * tm.integrate / wall, 100 * tm.kicks / wall,
                        100 * tm.merging / wall, 100 * tm.io / wall));
}

}  // namespace protogal
