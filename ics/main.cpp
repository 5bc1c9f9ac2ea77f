// protogal-ics: writes GADGET-style HDF5 initial conditions for one of the built-in models.
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "error.hpp"
#include "log.hpp"
#include "models.hpp"

int main(int argc, char** argv) {
  using namespace protogal;
  restart_with_huge_pages(argv);
  std::string models_help;
  for (const auto& m : ic_models()) models_help += "\n  " + m.name + ": " + m.description;
  CLI::App app{"protogal-ics: initial conditions as GADGET-style HDF5.\nModels:" + models_help, "protogal-ics"};
  CommonOptions common;
  std::string model_name, param_file, output;
  app.add_option("model", model_name, "model name")->required();
  app.add_option("params", param_file, "YAML parameter file (optional: defaults otherwise)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", output, "output HDF5 file")->type_name("OUT.hdf5");
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    if (common.help_params && model_name.empty()) {
      // Every model's parameters, each under its name (protogal-ics MODEL --help-params: one).
      for (const auto& m : ic_models()) {
        Parameters params;
        m.declare(params);
        std::printf("# protogal-ics %s: %s\n%s\n", m.name.c_str(), m.description.c_str(), params.describe().c_str());
      }
      return 0;
    }
    const IcModel& model = ic_model(model_name);
    Parameters params;
    model.declare(params);
    if (common.help_params) {
      std::fputs(params.describe().c_str(), stdout);
      return 0;
    }
    if (output.empty()) throw InputError("no output file given (-o OUT.hdf5)");
    cli_load_parameters(params, param_file, common);
    const Snapshot snap = model.make(params);
    write_snapshot(output, snap, &params, false);
    const std::string used = std::filesystem::path(output).replace_extension(".used.yml").string();
    params.write_used(used);
    log::info("wrote " + output + " (" + std::to_string(snap.particles.size()) + " particles) and " + used);
    return 0;
  });
}
