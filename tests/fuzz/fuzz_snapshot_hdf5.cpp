// read_snapshot on HDF5 files (ours, GADGET-2/4, SWIFT layouts). Most of what this finds
// lies inside libhdf5 itself (Debian's 1.10.8: a use-after-free in H5Aexists on a damaged
// object header, leaks on error paths), so it is run by hand (FUZZ_TARGETS=snapshot_hdf5
// tests/fuzz/run.sh), not in the test suite; the layouts are also mutated field by field in
// tests/foreign_snapshots.sh and cli_bad_input.sh.
#include <cstring>

#include "fuzz_util.hpp"
#include "snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 8 || std::memcmp(data, "\x89HDF\r\n\x1a\n", 8) != 0) return 0;  // the binary target's inputs
  return protogal_fuzz::run(data, size, ".hdf5", [](const std::string& path) { protogal::read_snapshot(path); });
}
