// read_snapshot on legacy GADGET binary files (SnapFormat 1 and 2, either byte order): every
// input that is not an HDF5 file goes to protogal's own binary reader.
#include <cstring>

#include "fuzz_util.hpp"
#include "snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size >= 8 && std::memcmp(data, "\x89HDF\r\n\x1a\n", 8) == 0) return 0;  // the HDF5 target's inputs
  return protogal_fuzz::run(data, size, ".dat", [](const std::string& path) { protogal::read_snapshot(path); });
}
