afsd_add_gtest(test_config LABEL unit
  SOURCES test_config.cpp
  LIBS afsd_config)
afsd_add_gtest(test_can_config LABEL unit
  SOURCES test_can_config.cpp
  LIBS afsd_config)
afsd_add_gtest(test_measured_points LABEL unit
  SOURCES test_measured_points.cpp
  LIBS afsd_config)
afsd_add_gtest(test_csv_table LABEL unit
  SOURCES test_csv_table.cpp
  LIBS afsd_config)
# docs/configuration.md's key table against the shipped config/afsd-feeder.yaml.
afsd_add_gtest(test_config_docs LABEL unit SOURCES test_config_docs.cpp)
# GCC 12's <regex> warns maybe-uninitialized inside libstdc++ (std::function in _NFA) under the
# sanitizer build's optimisation: a false positive in the library, not in this test.
target_compile_options(test_config_docs PRIVATE -Wno-maybe-uninitialized)
# config/80-afsd-can0.network against the shipped config (its BitRate) and systemd-networkd's keys.
afsd_add_gtest(test_network_file LABEL unit
  SOURCES test_network_file.cpp
  LIBS afsd_config)
