// The one CSV reader (config/csv_table.hpp) on arbitrary text, as its callers use it: afsd-plot
// reads any header and takes numbers from the columns it is told (here every cell, as a number and
// as a boolean), afsd-model calibrate reads measured points and afsd-model fit jam observations
// (config/measured_points.hpp). A refusal must be a ConfigError.
#include <cstdint>

#include "config/csv_table.hpp"
#include "config/measured_points.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using afsd::config::ConfigError;
  const auto path = afsd::fuzz::write_input("table.csv", data, size);
  try {
    const auto table = afsd::config::CsvTable::read(path, "CSV file");
    for (const auto& row : table.rows()) {
      for (std::size_t column = 0; column < table.header().size(); ++column) {
        try {
          (void)table.number(row, column);
        } catch (const ConfigError&) {}
        try {
          (void)table.number(row, column, {0.0, 1000.0, "mm/s"});
        } catch (const ConfigError&) {}
        try {
          (void)table.boolean(row, column);
        } catch (const ConfigError&) {}
      }
    }
    (void)table.find_column("u_mm_s");
  } catch (const ConfigError&) {}
  try {
    (void)afsd::config::load_measured_points(path, 0.91);
  } catch (const ConfigError&) {}
  try {
    (void)afsd::config::load_jam_observations(path, 0.91);
  } catch (const ConfigError&) {}
  return 0;
}
