// The YAML parameter reader (every type, unit, bound and choice check), with the table of
// the largest initial-conditions model.
#include "cdm.hpp"
#include "fuzz_util.hpp"
#include "params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return protogal_fuzz::run(data, size, ".yml", [](const std::string& path) {
    protogal::Parameters p;
    protogal::cdm_declare_params(p);
    p.read_file(path);
    p.resolve();
  });
}
