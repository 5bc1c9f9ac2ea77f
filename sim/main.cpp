// protogal-sim: evolves particles from GADGET-style HDF5 initial conditions; under mpirun,
// collisionless isolated runs on several processes (issue 15).
#include <csignal>
#include <cstdio>

#include "cli.hpp"
#include "error.hpp"
#include "log.hpp"
#include "processes.hpp"
#include "protogal_version.hpp"
#include "simulation.hpp"

namespace {
void on_signal(int sig) { protogal::g_stop_signal.store(sig); }
void on_checkpoint_signal(int) { protogal::g_checkpoint_signal.store(1); }
}  // namespace

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  const ProcessGroup processes(argc, argv);
  CLI::App app{"protogal-sim: TreeSPH simulator (Barnes-Hut gravity, individual time steps).\n"
               "Reads PARAMS.yml; writes snapshots, energy.csv, timesteps.csv, timing.csv and\n"
               "used_parameters.yml into Output:directory. Exit status: 0 finished, 2 bad input,\n"
               "3 stopped early with a checkpoint (resume with --restart), 4 stopped by the conservation guard\n"
               "(Statistics:energy_limit, momentum_limit), 5 stopped on a numerical fault (crash.hdf5 written).\n"
               "SIGINT and SIGTERM checkpoint and stop; SIGUSR1 checkpoints and goes on; a file STOP in\n"
               "Output:directory checkpoints and stops (it is removed).",
               "protogal-sim"};
  CommonOptions common;
  std::string param_file;
  bool restart = false, progress = false;
  app.add_option("params", param_file, "YAML parameter file")->type_name("PARAMS.yml");
  app.add_flag("--restart", restart, "resume from Output:directory/restart/restart.hdf5");
  app.add_flag("--progress", progress,
               "progress on stderr even with -q: a line at the start, at most one every 10 s (rewritten in place "
               "on a terminal) and one at the end, labelled with Output:directory");
  cli_add_common_options(app, common);
  int run_status = -1;  // what every process's run ended with (3, 4 and 5 are agreed between them)
  const int status = cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters params;
    Simulation::declare(params);
    if (common.help_params) {
      std::fputs(params.describe().c_str(), stdout);
      return 0;
    }
    if (param_file.empty()) throw InputError("no parameter file given (usage: protogal-sim PARAMS.yml)");
    cli_load_parameters(params, param_file, common);
    log::info(log::format("protogal %s (git %s)", build::version, build::git_commit));
    Simulation sim(params, processes);
    if (progress && processes.is_root()) sim.show_progress(params.string("Output", "directory"));
    if (restart) sim.resume();
    else sim.start();
    if (processes.is_root()) params.write_used(params.string("Output", "directory") + "/used_parameters.yml");
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGUSR1, on_checkpoint_signal);
    run_status = sim.run();
    return run_status;
  });
  return processes.finish(status, status == run_status);
}
