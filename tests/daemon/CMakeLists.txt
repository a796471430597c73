afsd_add_gtest(test_control LABEL unit
  SOURCES test_control_policy.cpp test_jam_supervisor.cpp
  LIBS afsd_control afsd_config)
afsd_add_gtest(test_loop_parameters LABEL unit
  SOURCES test_loop_parameters.cpp
  LIBS afsd_daemon)
afsd_add_gtest(test_lifecycle LABEL unit
  SOURCES test_lifecycle.cpp
  LIBS afsd_daemon)
afsd_add_gtest(test_commissioning LABEL unit
  SOURCES test_commissioning.cpp
  LIBS afsd_daemon)
afsd_add_gtest(test_deadline_skip LABEL unit
  SOURCES test_deadline_skip.cpp)
target_include_directories(test_deadline_skip PRIVATE ${CMAKE_SOURCE_DIR})
afsd_add_gtest(test_rt LABEL unit
  SOURCES test_rt.cpp
  LIBS afsd_rt)
afsd_add_gtest(test_systemd LABEL unit
  SOURCES test_systemd.cpp
  LIBS afsd_systemd)
afsd_add_gtest(test_feeder_loop_time LABEL integration
  SOURCES test_feeder_loop_time.cpp
  LIBS afsd_daemon afsd_sim_drives)
afsd_add_gtest(test_daemon_closed_loop LABEL integration
  SOURCES test_daemon_closed_loop.cpp
  LIBS afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_daemon_closed_loop afsd-feederd afsd-cmd afsd-monitor)

# The closed-loop scenarios on real vcan: each test boots User-Mode Linux (scripts/uml-run.sh as the
# emulator), with afsd-sim-drive as a separate process.
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_SOURCE_DIR}/scripts/uml-run.sh)
afsd_add_gtest(test_daemon_hil LABEL hil PREFIX vcan.
  SOURCES test_daemon_closed_loop.cpp
  LIBS afsd_models afsd_config afsd_asda_a2 nlohmann_json::nlohmann_json Threads::Threads)
unset(CMAKE_CROSSCOMPILING_EMULATOR)
target_compile_definitions(test_daemon_hil PRIVATE AFSD_DAEMON_HIL=1)
add_dependencies(test_daemon_hil afsd-feederd afsd-cmd afsd-monitor afsd-sim-drive)

# Commissioning through the daemon (SDO, NMT reset, drive identity): in-process drives, and again
# in User-Mode Linux on vcan0 with the CAN error counters and the daemon's bus-off restart.
afsd_add_gtest(test_daemon_commissioning LABEL integration
  SOURCES test_daemon_commissioning.cpp
  LIBS afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_daemon_commissioning afsd-feederd afsd-cmd afsd-monitor)
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_SOURCE_DIR}/scripts/uml-run.sh)
afsd_add_gtest(test_daemon_commissioning_hil LABEL hil PREFIX vcan.
  SOURCES test_daemon_commissioning.cpp
  LIBS afsd_config nlohmann_json::nlohmann_json Threads::Threads)
unset(CMAKE_CROSSCOMPILING_EMULATOR)
target_compile_definitions(test_daemon_commissioning_hil PRIVATE AFSD_DAEMON_HIL=1)
add_dependencies(test_daemon_commissioning_hil afsd-feederd afsd-cmd afsd-monitor afsd-sim-drive)

# The DEM twin with the daemon as a process: the reduced case from the settled bed the
# dem_settled_bed fixture leaves; serial, since a busy DEM would load the cores other tests time.
afsd_add_gtest(test_daemon_dem LABEL integration
  SOURCES test_daemon_dem.cpp
  LIBS afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads
  PROPERTIES FIXTURES_REQUIRED dem_settled_bed RUN_SERIAL TRUE TIMEOUT 900)
add_dependencies(test_daemon_dem afsd-feederd afsd-cmd afsd-monitor afsd-dem)

# The flight recorder and the event log with the daemon as a process (docs/recorder.md).
afsd_add_gtest(test_daemon_recorder LABEL integration
  SOURCES test_daemon_recorder.cpp
  LIBS afsd_recorder afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_daemon_recorder afsd-feederd afsd-cmd afsd-monitor afsd-replay)
# bench/soak.sh for two minutes: the daemon on simulated drives under random commands, jams, faults
# and DEM points, with its checks (RSS, overruns against the host's steal and what its per-CPU probes
# lost, alarms, jams, omega boundary). Serial: it judges the loop's deadlines.
add_test(NAME soak.TwoMinutes COMMAND ${CMAKE_SOURCE_DIR}/bench/soak.sh 120 ${CMAKE_BINARY_DIR})
set_tests_properties(soak.TwoMinutes PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
                     FIXTURES_REQUIRED dem_settled_bed)
add_dependencies(integration_tests afsd-feederd afsd-cmd afsd-monitor afsd-model)
