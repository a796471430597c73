# The installed service under a real systemd: each test boots User-Mode Linux with systemd as PID 1
# on an overlay holding this build's `cmake --install` ($AFSD_DEB: the package instead), through
# scripts/uml-run.sh --systemd as the emulator (docs/install.md).
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_SOURCE_DIR}/scripts/uml-run.sh --systemd ${CMAKE_BINARY_DIR})
afsd_add_gtest(test_systemd_service LABEL hil PREFIX systemd.
  SOURCES test_systemd_service.cpp
  LIBS afsd_config nlohmann_json::nlohmann_json
  PROPERTIES FIXTURES_REQUIRED dem_settled_bed TIMEOUT 900)
unset(CMAKE_CROSSCOMPILING_EMULATOR)
target_include_directories(test_systemd_service PRIVATE ${CMAKE_SOURCE_DIR})
# Everything `cmake --install` installs.
add_dependencies(test_systemd_service afsd-feederd afsd-model afsd-monitor afsd-cmd afsd-dem afsd-sim-drive afsd-plot)

# afsd-feederd --check, and the default config of the build tree and of an installed program.
afsd_add_gtest(test_feederd_check LABEL integration
  SOURCES test_feederd_check.cpp LIBS afsd_config)
target_compile_definitions(test_feederd_check PRIVATE AFSD_INSTALLED_CONFIG_DIR="${AFSD_INSTALLED_CONFIG_DIR}")
target_include_directories(test_feederd_check PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(test_feederd_check afsd-feederd)

# The test support's child processes: bounded waits (tests/support/process.hpp).
afsd_add_gtest(test_process_support LABEL unit SOURCES test_process_support.cpp)
target_include_directories(test_process_support PRIVATE ${CMAKE_SOURCE_DIR})
