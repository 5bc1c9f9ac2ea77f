// Outputs appear under their final name only when complete (make and crashes see no halves).
#pragma once
#include <string>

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

 private:
  std::string final_;
  std::string temp_;
  bool committed_ = false;
};

void write_text_atomically(const std::string& path, const std::string& text);

/// Creates the parent directory of `path` if needed.
void ensure_parent_directory(const std::string& path);

}  // namespace protogal
