// Levelled logging to stderr; one process-wide level set from the command line.
#pragma once
#include <cstdio>
#include <string>

namespace protogal::log {

enum class Level { error = 0, warn = 1, info = 2, debug = 3 };

void set_level(Level level);
Level level();
/// The most that set_level may ask for from now on: the processes other than rank 0 report
/// errors only, whatever -v or -q asks.
void cap_level(Level most);
void write(Level level, const std::string& message);

inline void error(const std::string& m) { write(Level::error, m); }
inline void warn(const std::string& m) { write(Level::warn, m); }
inline void info(const std::string& m) { write(Level::info, m); }
inline void debug(const std::string& m) { write(Level::debug, m); }

/// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace protogal::log
