// Shared by the fuzz targets: the fuzzer's bytes as a file (every reader takes a path), and
// the rule that bad input may only ever be refused with an InputError.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "error.hpp"

namespace protogal_fuzz {

/// Writes the input to a per-process scratch file ending in `suffix` and returns its path.
inline std::string as_file(const uint8_t* data, size_t size, const std::string& suffix) {
  const std::string path = "/tmp/protogal_fuzz_" + std::to_string(getpid()) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

/// Runs `read` on the input as a file: a clean refusal (InputError) is fine; any other
/// exception escapes and libFuzzer reports it with the input, as it does crashes.
template <class Read>
int run(const uint8_t* data, size_t size, const std::string& suffix, Read&& read) {
  const std::string path = as_file(data, size, suffix);
  try {
    read(path);
  } catch (const protogal::InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}

}  // namespace protogal_fuzz
