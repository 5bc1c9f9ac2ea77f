#include "atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "error.hpp"

namespace protogal {

namespace fs = std::filesystem;

AtomicPath::AtomicPath(std::string final_path) : final_(std::move(final_path)) {
  ensure_parent_directory(final_);
  temp_ = final_ + ".tmp." + std::to_string(::getpid());
}

AtomicPath::~AtomicPath() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicPath::commit() {
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw InputError("cannot move '" + temp_ + "' to '" + final_ + "': " + ec.message());
  committed_ = true;
}

void AtomicPath::commit_keeping_previous(const std::string& backup) {
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    fs::remove(backup, ec);
    fs::create_hard_link(final_, backup, ec);
    if (ec) fs::copy_file(final_, backup, fs::copy_options::overwrite_existing, ec);
    if (ec) throw InputError("cannot keep '" + final_ + "' as '" + backup + "': " + ec.message());
  }
  commit();
}

int remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t at = name.rfind(".tmp.");
    if (at == std::string::npos) continue;
    const std::string digits = name.substr(at + 5);
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    // Ours is stale too (called before this process writes; a container may reuse a pid).
    if (pid != ::getpid() && (::kill(pid, 0) == 0 || errno != ESRCH)) continue;  // its writer may still run
    if (fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

void write_text_atomically(const std::string& path, const std::string& text) {
  AtomicPath out(path);
  {
    std::ofstream f(out.temp());
    if (!f) throw InputError("cannot write '" + path + "'");
    f << text;
    f.close();
    if (!f) throw InputError("error while writing '" + path + "'");
  }
  out.commit();
}

void ensure_parent_directory(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw InputError("cannot create directory '" + parent.string() + "': " + ec.message());
}

}  // namespace protogal
