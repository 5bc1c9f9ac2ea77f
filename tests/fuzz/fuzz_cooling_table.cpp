// The Sutherland & Dopita CIE table reader, then a use of the table it built.
#include "cooling_table.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return protogal_fuzz::run(data, size, ".cie", [](const std::string& path) {
    const protogal::CoolingTable t = protogal::CoolingTable::sutherland_dopita(path);
    (void)t.integrate(1e12, 1e-24, 1e13, 0.0, 0.0);
    (void)t.temperature(1e13);
  });
}
