#include "data_files.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "error.hpp"

namespace fs = std::filesystem;

namespace protogal {

namespace {

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::vector<std::string> data_directories() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("PROTOGAL_DATA_DIR"); env && *env) candidates.emplace_back(env);
  if (const std::string bin = executable_dir(); !bin.empty())
    candidates.push_back((fs::path(bin) / ".." / "share" / "protogal" / "data").lexically_normal().string());
  candidates.emplace_back(PROTOGAL_SOURCE_DATA_DIR);
  std::vector<std::string> dirs;
  for (const auto& c : candidates)
    if (is_dir(c) && std::find(dirs.begin(), dirs.end(), c) == dirs.end()) dirs.push_back(c);
  return dirs;
}

std::vector<std::string> data_names(const DataKind& kind) {
  std::vector<std::string> names;
  for (const auto& dir : data_directories()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / kind.folder, ec)) {
      const fs::path f = e.path();
      if (!e.is_regular_file() || f.extension() == ".sha1sum") continue;  // checksums are no tables
      if (!kind.extension.empty() && f.extension() != kind.extension) continue;
      names.push_back(kind.extension.empty() ? f.filename().string() : f.stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string resolve_data_file(const std::string& value, const DataKind& kind, const std::string& key) {
  if (value.empty()) throw InputError(key + ": no table given (a file or one of: " + join(data_names(kind)) + ")");
  if (is_file(value)) return value;
  if (value.find('/') != std::string::npos) throw InputError(key + ": cannot read '" + value + "'");
  const std::vector<std::string> dirs = data_directories();
  for (const auto& dir : dirs) {
    const fs::path f = fs::path(dir) / kind.folder / (value + kind.extension);
    if (is_file(f)) return f.string();
  }
  const std::vector<std::string> names = data_names(kind);
  throw InputError(key + ": '" + value + "' is neither a file nor a known table (looked in " +
                   (dirs.empty() ? std::string("no data folder: set PROTOGAL_DATA_DIR") : join(dirs)) +
                   (names.empty() ? std::string(")") : "; available: " + join(names) + ")"));
}

}  // namespace protogal
