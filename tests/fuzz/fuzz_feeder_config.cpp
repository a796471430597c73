// The daemon's config loader on arbitrary text as afsd-feeder.yaml, beside a copy of the shipped
// config directory (so the powders and files it names are there): load_feeder_config() and, for a
// config that loads, the loop's parameters built from it, as afsd-feederd does at start. A refusal
// must be a ConfigError; anything else that escapes (a yaml-cpp exception, std::out_of_range...)
// is a finding.
#include <cstdint>
#include <filesystem>

#include "config/feeder_config.hpp"
#include "daemon/loop_parameters.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::filesystem::path dir = afsd::fuzz::scratch_dir() / "config";
  std::filesystem::copy(std::filesystem::path(AFSD_SOURCE_DIR) / "config", dir,
                        std::filesystem::copy_options::recursive);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = afsd::fuzz::write_input("config/afsd-feeder.yaml", data, size);
  try {
    const afsd::config::FeederConfig config = afsd::config::load_feeder_config(path);
    (void)afsd::daemon::make_loop_parameters(config, 1);
  } catch (const afsd::config::ConfigError&) {}
  return 0;
}
