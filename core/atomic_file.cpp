#include "atomic_file.hpp"

#include <unistd.h>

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
