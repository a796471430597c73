// The powder file loader on arbitrary text (powders/<name>.yaml). A refusal must be a ConfigError.
#include <cstdint>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)afsd::config::load_powder(afsd::fuzz::write_input("P.yaml", data, size));
  } catch (const afsd::config::ConfigError&) {}
  return 0;
}
