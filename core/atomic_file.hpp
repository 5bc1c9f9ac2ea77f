// Outputs appear under their final name only when complete (make and crashes see no halves).
#pragma once
#include <string>

#include "error.hpp"

namespace protogal {

/// A temporary path beside `final_path`; commit() renames it into place, and the
/// destructor removes it if commit() was never reached (an exception, a bad input).
class AtomicPath {
 public:
  explicit AtomicPath(std::string final_path);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  const std::string& temp() const { return temp_; }
  const std::string& final_path() const { return final_; }
  void commit();
  /// commit(), with the file it replaces kept as `backup` (a hard link, so the final name
  /// exists at every instant: a kill anywhere leaves the old file or the new one).
  void commit_keeping_previous(const std::string& backup);

 private:
  std::string final_;
  std::string temp_;
  bool committed_ = false;
};

/// Removes the temporaries (`NAME.tmp.PID`) left in `dir` by processes that no longer run
/// (a run killed while it wrote), and any carrying this process's own pid: call it before
/// this process writes there. Returns how many.
int remove_stale_temporaries(const std::string& dir);

/// Runs `write`, reporting any failure (a full disk, a write error) as "cannot write 'PATH': why".
template <class Write>
void write_named(const std::string& path, Write&& write) {
  try {
    write();
  } catch (const InputError& e) {
    throw InputError("cannot write '" + path + "': " + e.what());
  }
}

void write_text_atomically(const std::string& path, const std::string& text);

/// Creates the parent directory of `path` if needed.
void ensure_parent_directory(const std::string& path);

}  // namespace protogal
