// A CAMB/CLASS-style transfer-function table (CDM:transfer_table), then a look-up.
#include "fuzz_util.hpp"
#include "power_spectrum.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return protogal_fuzz::run(data, size, ".dat", [](const std::string& path) {
    const protogal::TransferTable t(path, 2);
    (void)t(0.1);
  });
}
