// CSV tables as protogal writes them: '#' comment lines (provenance and units), one
// line of column names, then numeric rows written with full precision.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace protogal {

struct CsvTable {
  std::vector<std::string> comments;  ///< without the leading "# "
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  /// Index of a column; throws InputError naming the file when it is missing.
  size_t column(const std::string& name, const std::string& file = "") const;
  std::vector<double> values(const std::string& name, const std::string& file = "") const;
};

/// The header (comments + column line) as text.
std::string csv_header(const std::vector<std::string>& comments, const std::vector<std::string>& columns);
/// One row, comma separated, %.17g.
std::string csv_row(const std::vector<double>& row);
void write_csv(const std::string& path, const CsvTable& table);
/// Reads a table written by write_csv (or any CSV with one header line of names).
CsvTable read_csv(const std::string& path);

/// A table a run appends to row by row (statistics, time steps, merges), in whole rows
/// written through, so that a checkpoint's record of its length is what is on disk.
/// create: a new file with its header; resume: the file cut back to `bytes`, its length at
/// the checkpoint (InputError when it is shorter).
void create_appended_csv(std::ofstream& out, const std::string& path, const std::string& header);
void resume_appended_csv(std::ofstream& out, const std::string& path, uint64_t bytes);

/// A plain text table of whitespace-separated numbers ('#' starts a comment, blank lines
/// skipped), as output lists and transfer functions come: each row with its line number.
/// InputError naming `what`, the file and the line when a line holds anything else.
struct NumberRow {
  int line = 0;
  std::vector<double> values;
};
std::vector<NumberRow> read_number_rows(const std::string& path, const std::string& what);

}  // namespace protogal
