# afsd_config: loading and validating the YAML configuration and the CSV files (measured points,
# jam observations, plot data) (boundary code: throws ConfigError).
add_library(afsd_config
  csv_table.cpp
  feeder_config.cpp
  measured_points.cpp
  dem_case.cpp
)
target_include_directories(afsd_config PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_config PUBLIC afsd_models afsd_dem afsd_yaml)
target_compile_definitions(afsd_config PRIVATE AFSD_CONFIG_DIR="${AFSD_CONFIG_DIR}"
  AFSD_INSTALLED_CONFIG_DIR="${AFSD_INSTALLED_CONFIG_DIR}" AFSD_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
