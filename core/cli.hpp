// The command-line contract shared by every protogal executable:
// --help, an optional YAML parameter file, repeatable -P Section:key=value overrides,
// -v/-q for the log level, --help-params for the parameter table, and a one-line
// reason with a non-zero exit on failure.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "params.hpp"

namespace protogal {

/// The first call of every executable's main, before MPI starts: where glibc's malloc does
/// not yet put large arrays on transparent huge pages (GLIBC_TUNABLES glibc.malloc.hugetlb=1),
/// starts the program again, the same process with the same arguments, with it set. A fresh
/// page of 4 kB costs as much as writing 200 kB once it is there on the machines measured, and
/// the runs make arrays afresh every step (docs/scaling.md, "Fresh pages"). PROTOGAL_HUGE_PAGES=0
/// in the environment keeps the ordinary pages.
void restart_with_huge_pages(char** argv);

struct CommonOptions {
  std::vector<std::string> overrides;
  bool verbose = false;
  bool quiet = false;
  bool help_params = false;
};

void cli_add_common_options(CLI::App& app, CommonOptions& opts);

/// Applies -v/-q to the log level.
void cli_apply_log_level(const CommonOptions& opts);

/// Reads `file` (may be empty: all defaults), applies the overrides and resolves.
void cli_load_parameters(Parameters& params, const std::string& file, const CommonOptions& opts);

/// Parses the command line with `app` and runs `body`, turning every failure into
/// "PROGRAM: error: reason" on stderr. Exit codes: 0 success, 1 internal error,
/// 2 bad input or usage, or whatever `body` returns.
int cli_run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// A tool of the shape `TOOL INPUT [PARAMS.yml] -o OUTPUT`, with the common options:
/// `declare` fills the parameter table (--help-params prints it), `body` runs with the
/// parameters resolved.
struct FileTool {
  std::string name, description;
  std::string input_name, input_help, output_help;
  std::function<void(Parameters&)> declare;
  std::function<void(const Parameters&, const std::string& input, const std::string& output)> body;
};
int cli_run_file_tool(int argc, char** argv, const FileTool& tool);

}  // namespace protogal
