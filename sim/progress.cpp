#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

#include "log.hpp"

namespace protogal {

void ProgressReporter::configure(std::string name, bool always) {
  name_ = std::move(name);
  always_ = always;
  terminal_ = always && isatty(STDERR_FILENO);
}

void ProgressReporter::emit(const std::string& line, bool transient) {
  const std::string text = "[" + name_ + "] " + line;
  if (!always_) {
    log::info(text);
    return;
  }
  if (terminal_ && transient) {
    std::fprintf(stderr, "\r%s\033[K", text.c_str());
    open_line_ = true;
  } else {
    std::fprintf(stderr, "%s%s\n", open_line_ ? "\r\033[K" : "", text.c_str());
    open_line_ = false;
  }
  std::fflush(stderr);
}

void ProgressReporter::start(const std::string& what) { emit(what, false); }

void ProgressReporter::update(double wall_now, double elapsed, const std::string& where, double fraction,
                              const std::string& extra, bool force) {
  if (last_wall_ < 0) last_wall_ = wall_now;  // the first line 10 s after the start line
  if (!force && wall_now - last_wall_ < 10.0) return;
  last_wall_ = wall_now;
  const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0.0;
  emit(log::format("%s (%.1f%%), elapsed %.0f s, est. left %.0f s, %s", where.c_str(), 100 * fraction, elapsed, left,
                   extra.c_str()),
       true);
}

void ProgressReporter::finish(const std::string& what) { emit(what, false); }

}  // namespace protogal
