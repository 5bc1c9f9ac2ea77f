#include "log.hpp"

#include <cstdarg>
#include <vector>

namespace protogal::log {

namespace {
Level g_level = Level::info, g_cap = Level::debug;
const char* prefix(Level l) {
  switch (l) {
    case Level::error: return "error: ";
    case Level::warn: return "warning: ";
    case Level::debug: return "debug: ";
    default: return "";
  }
}
}  // namespace

void set_level(Level level) { g_level = static_cast<int>(level) < static_cast<int>(g_cap) ? level : g_cap; }
void cap_level(Level most) {
  g_cap = most;
  set_level(g_level);
}
Level level() { return g_level; }

void write(Level l, const std::string& message) {
  if (static_cast<int>(l) > static_cast<int>(g_level)) return;
  std::fprintf(stderr, "%s%s\n", prefix(l), message.c_str());
  std::fflush(stderr);
}

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::vector<char> buf(static_cast<size_t>(n) + 1);
  std::vsnprintf(buf.data(), buf.size(), fmt, args);
  va_end(args);
  return std::string(buf.data(), static_cast<size_t>(n));
}

}  // namespace protogal::log
