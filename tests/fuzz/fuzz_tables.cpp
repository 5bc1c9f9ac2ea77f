// The text tables users hand the tools: an output list (Output:output_list) and the
// statistics file protogal-energy conservation reads.
#include "csv.hpp"
#include "energy.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return protogal_fuzz::run(data, size, ".csv", [](const std::string& path) {
    try {
      (void)protogal::read_number_rows(path, "Output:output_list");
    } catch (const protogal::InputError&) {
    }
    (void)protogal::conservation_from_statistics(protogal::read_csv(path), path);
  });
}
