#include "cli.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#if defined(__linux__)
#include <unistd.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "error.hpp"
#include "log.hpp"

namespace protogal {

void restart_with_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
  const char* choice = std::getenv("PROTOGAL_HUGE_PAGES");
  if (choice && std::string(choice) == "0") return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string now = tunables ? tunables : "";
  if (now.find("glibc.malloc.hugetlb") != std::string::npos) return;  // set already, or by the user
  const std::string wanted = now.empty() ? "glibc.malloc.hugetlb=1" : now + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", wanted.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Only where the program cannot be started again: it goes on with the ordinary pages, and
  // the environment says so to what -v logs and to the programs it starts.
  if (tunables)
    setenv("GLIBC_TUNABLES", now.c_str(), 1);
  else
    unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

void cli_add_common_options(CLI::App& app, CommonOptions& opts) {
  app.add_option("-P,--param", opts.overrides,
                 "override one parameter, Section:key=value (repeatable)")
      ->type_name("S:K=V");
  app.add_flag("-v,--verbose", opts.verbose, "more log output (debug level)");
  app.add_flag("-q,--quiet", opts.quiet, "only warnings and errors");
  app.add_flag("--help-params", opts.help_params,
               "list every parameter this program takes, with type, unit and default");
}

void cli_apply_log_level(const CommonOptions& opts) {
  if (opts.verbose) log::set_level(log::Level::debug);
  if (opts.quiet) log::set_level(log::Level::warn);
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  log::debug(tunables && std::string(tunables).find("glibc.malloc.hugetlb=1") != std::string::npos
                 ? std::string("large arrays on transparent huge pages (GLIBC_TUNABLES=") + tunables + ")"
                 : std::string("large arrays on ordinary pages"));
}

void cli_load_parameters(Parameters& params, const std::string& file, const CommonOptions& opts) {
  if (!file.empty()) params.read_file(file);
  for (const auto& o : opts.overrides) params.set_override(o);
  params.resolve();
}

namespace {

// --help-params answers without the arguments a run needs: nothing is required then.
void drop_requirements(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) o->required(false);
  app.require_subcommand(0);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) drop_requirements(*sub);
}

}  // namespace

int cli_run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  const std::string prog = app.get_name();
  // A file-size limit (ulimit -f) then fails the write, which is reported and cleaned up
  // like a full disk, instead of killing the process mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
#if defined(__GLIBC__)
  // Arrays of 128 kB and more in pages of their own, returned to the system when freed.
  // glibc otherwise raises this threshold after each large free, up to 32 MB, and serves
  // the arrays of the next steps from a heap whose holes it cannot give back: 100 MB more
  // resident memory per process in a 10^6-particle run on 2 processes (docs/scaling.md),
  // and no faster.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--help-params") drop_requirements(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s (see --help)\n", prog.c_str(), e.what());
    return 2;
  }
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", prog.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", prog.c_str(), e.what());
    return 1;
  }
}

int cli_run_file_tool(int argc, char** argv, const FileTool& tool) {
  CLI::App app{tool.description, tool.name};
  CommonOptions common;
  std::string input, param_file, output;
  app.add_option(tool.input_name, input, tool.input_help)->required();
  app.add_option("params", param_file, "YAML parameter file (optional)")->type_name("PARAMS.yml");
  app.add_option("-o,--output", output, tool.output_help)->required();
  cli_add_common_options(app, common);
  return cli_run(app, argc, argv, [&]() -> int {
    cli_apply_log_level(common);
    Parameters prm;
    tool.declare(prm);
    if (common.help_params) {
      std::fputs(prm.describe().c_str(), stdout);
      return 0;
    }
    cli_load_parameters(prm, param_file, common);
    tool.body(prm, input, output);
    return 0;
  });
}

}  // namespace protogal
