// protogal-energy: energy-diffusion statistics from snapshots, and conservation
// statistics from the simulator's energy.csv (paper Sect. 4.1, Table 1, Figs. 2-3).
#include <algorithm>
#include <cstdio>

#include "cli.hpp"
#include "energy.hpp"
#include "error.hpp"
#include "log.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  CLI::App app{"protogal-energy: energy diffusion (S, mean, D, log-log slope) from a series of snapshots,\n"
               "and maximum deviations of conserved quantities from a statistics file.",
               "protogal-energy"};
  CommonOptions common;
  cli_add_common_options(app, common);
  app.require_subcommand(1);

  std::vector<std::string> snaps;
  std::string out, fit_out, particles_out;
  auto* diff = app.add_subcommand("diffusion", "delta_i = (E_i(t) - E_i(t0))/E_i(t0) for each snapshot after the first");
  diff->add_option("snapshots", snaps, "snapshots in time order; the first is the reference")->required();
  diff->add_option("-o,--output", out, "CSV: time, S, mean, N per snapshot")->required();
  diff->add_option("--fit", fit_out, "CSV: D (S^2 = D t), log-log slope of S(t) and its error");
  diff->add_option("--particles", particles_out, "CSV: E_i(t0) and delta_i of every particle at the last snapshot");

  std::string stats_file, cons_out;
  auto* cons = app.add_subcommand("conservation", "maximum deviations of E, p, L and the centre of mass");
  cons->add_option("statistics", stats_file, "energy.csv written by protogal-sim")->required();
  cons->add_option("-o,--output", cons_out, "CSV with one row of maxima")->required();

  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    if (common.help_params) {
      std::puts("protogal-energy takes no parameters: its subcommands take files and options (see --help).");
      return 0;
    }
    if (*diff) {
      if (snaps.size() < 2) throw InputError("diffusion needs at least two snapshots");
      const Snapshot ref = read_snapshot(snaps[0]);
      CsvTable table;
      table.comments = {"energy diffusion relative to " + snaps[0] + " (time in the snapshots' internal units)",
                        "S = standard deviation and mean of delta_i = (E_i(t) - E_i(t0))/E_i(t0), E_i = v^2/2 + Phi_i"};
      table.columns = {"time", "S", "mean", "N"};
      std::vector<DiffusionPoint> points;
      std::vector<std::pair<double, double>> deltas;
      for (size_t k = 1; k < snaps.size(); ++k) {
        const Snapshot s = read_snapshot(snaps[k]);
        const DiffusionPoint pt = energy_diffusion(ref, s, k + 1 == snaps.size() ? &deltas : nullptr);
        points.push_back(pt);
        table.rows.push_back({pt.time, pt.S, pt.mean, double(pt.n)});
      }
      const DiffusionFit f = fit_diffusion(points);
      table.comments.push_back(log::format("fit: D = %.6e (S^2 = D t), slope of log S vs log t = %.4f +- %.4f", f.D,
                                           f.slope, f.slope_error));
      write_csv(out, table);
      if (!fit_out.empty()) {
        CsvTable ft;
        ft.comments = {"least-squares fits to the diffusion table " + out + "; D in 1/time (internal units)"};
        ft.columns = {"D", "slope", "slope_error", "S_final", "mean_final", "t_final"};
        ft.rows = {{f.D, f.slope, f.slope_error, points.back().S, points.back().mean, points.back().time}};
        write_csv(fit_out, ft);
      }
      if (!particles_out.empty()) {
        CsvTable pt;
        pt.comments = {"per-particle energy change between " + snaps.front() + " and " + snaps.back() +
                       "; E0 in (internal velocity)^2"};
        pt.columns = {"E0", "delta"};
        for (const auto& [e, d] : deltas) pt.rows.push_back({e, d});
        write_csv(particles_out, pt);
      }
      log::info(log::format("D = %.4e, slope = %.3f +- %.3f, S(t_final = %g) = %.4e", f.D, f.slope, f.slope_error,
                            points.back().time, points.back().S));
    } else {
      const ConservationSummary s = conservation_from_statistics(read_csv(stats_file), stats_file);
      CsvTable t;
      t.comments = {"maximum deviations over the run in " + stats_file + " (internal units; dE_rel dimensionless)"};
      t.columns = {"dE_rel_max", "dp_max", "dL_max", "dxcm_max", "levels_max", "dt_min", "t_final", "rows"};
      t.rows = {{s.max_rel_energy, s.max_momentum, s.max_angular_momentum, s.max_com_shift, s.max_levels, s.min_step,
                 s.final_time, double(s.rows)}};
      write_csv(cons_out, t);
      log::info(log::format("max |dE/E| = %.3e, |dp| = %.3e, |dL| = %.3e, |dx_cm| = %.3e, levels %g, dt_min %g",
                            s.max_rel_energy, s.max_momentum, s.max_angular_momentum, s.max_com_shift, s.max_levels,
                            s.min_step));
    }
    return 0;
  });
}
