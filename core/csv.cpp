#include "csv.hpp"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "atomic_file.hpp"
#include "error.hpp"

namespace protogal {

size_t CsvTable::column(const std::string& name, const std::string& file) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw InputError((file.empty() ? std::string("table") : "'" + file + "'") + ": missing column '" + name + "'");
}

std::vector<double> CsvTable::values(const std::string& name, const std::string& file) const {
  const size_t c = column(name, file);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[c]);
  return v;
}

std::string csv_header(const std::vector<std::string>& comments, const std::vector<std::string>& columns) {
  std::string s;
  for (const auto& c : comments) s += "# " + c + "\n";
  for (size_t i = 0; i < columns.size(); ++i) s += (i ? "," : "") + columns[i];
  return s + "\n";
}

std::string csv_row(const std::vector<double>& row) {
  std::string s;
  char buf[40];
  for (size_t i = 0; i < row.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", row[i]);
    s += (i ? "," : "");
    s += buf;
  }
  return s + "\n";
}

void write_csv(const std::string& path, const CsvTable& t) {
  std::string text = csv_header(t.comments, t.columns);
  for (const auto& r : t.rows) text += csv_row(r);
  write_text_atomically(path, text);
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read '" + path + "'");
  CsvTable t;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    if (line[0] == '#') {
      t.comments.push_back(line.size() > 2 ? line.substr(2) : "");
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (t.columns.empty()) {
      t.columns = cells;
      continue;
    }
    if (cells.size() != t.columns.size())
      throw InputError("'" + path + "':" + std::to_string(lineno) + ": expected " +
                       std::to_string(t.columns.size()) + " columns, found " + std::to_string(cells.size()));
    std::vector<double> row;
    for (const auto& c : cells) {
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0' || errno == ERANGE)
        throw InputError("'" + path + "':" + std::to_string(lineno) + ": '" + c + "' is not a number");
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  if (t.columns.empty()) throw InputError("'" + path + "': no header line of column names");
  return t;
}

std::vector<NumberRow> read_number_rows(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(what + ": cannot read '" + path + "'");
  std::vector<NumberRow> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    NumberRow r{lineno, {}};
    double x;
    while (ss >> x) r.values.push_back(x);
    if (!ss.eof())
      throw InputError("'" + path + "':" + std::to_string(lineno) + ": " + what + ": expected numbers, got '" + line + "'");
    if (!r.values.empty()) rows.push_back(std::move(r));
  }
  return rows;
}

void create_appended_csv(std::ofstream& out, const std::string& path, const std::string& header) {
  out.open(path, std::ios::trunc);
  out << header;
  out.flush();
  if (!out) throw InputError("cannot write '" + path + "'");
}

void resume_appended_csv(std::ofstream& out, const std::string& path, uint64_t bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path) || fs::file_size(path, ec) < bytes)
    throw InputError("'" + path + "': shorter than at the checkpoint (" + std::to_string(bytes) +
                     " bytes); cannot resume");
  fs::resize_file(path, bytes, ec);
  if (ec) throw InputError("cannot cut '" + path + "' back to its length at the checkpoint: " + ec.message());
  out.open(path, std::ios::app);
  if (!out) throw InputError("cannot append to '" + path + "'");
}

}  // namespace protogal
