// Progress of a run that a person can follow: a line when it starts, a line at most every
// 10 s while it runs (where it is on its time line, elapsed and estimated time left) and a
// line when it ends. On a terminal the running line is rewritten in place (carriage
// return), so a long run does not scroll; elsewhere (make's log, a file) it is one plain
// line per 10 s, so a log does not flood.
#pragma once
#include <string>

namespace protogal {

class ProgressReporter {
 public:
  /// `name` labels every line. `always`: print even when -q hides info lines (the
  /// simulator's --progress, which the pipelines use).
  void configure(std::string name, bool always);

  void start(const std::string& what);
  /// `where`: "z = 3.2 -> 0" or "t = 0.4 / 3"; `fraction` of the time line done; `extra`
  /// (steps, active particles) appended. Prints when due or when `force`.
  void update(double wall_now, double elapsed, const std::string& where, double fraction, const std::string& extra,
              bool force);
  void finish(const std::string& what);

 private:
  void emit(const std::string& line, bool transient);

  std::string name_;
  bool always_ = false;
  bool terminal_ = false;
  bool open_line_ = false;  ///< a transient line is on the terminal, not yet ended
  double last_wall_ = -1;
};

}  // namespace protogal
