add_subdirectory(dds)
add_subdirectory(control)
add_subdirectory(rt)
add_subdirectory(systemd)
add_subdirectory(recorder)

# afsd_daemon: the real-time loop (feeder_loop.cpp the cycle; loop_lifecycle.cpp, loop_commands.cpp and
# loop_commissioning.cpp its other rooms), command validation and the loop's parameters.
add_library(afsd_daemon
  can_watch.cpp
  commands.cpp
  commissioning.cpp
  alarm_book.cpp
  feeder_loop.cpp
  loop_drive.cpp
  loop_commands.cpp
  loop_commissioning.cpp
  loop_lifecycle.cpp
  loop_parameters.cpp
  telemetry.cpp
)
target_include_directories(afsd_daemon PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_daemon PUBLIC afsd_control afsd_rt afsd_dds_bridge afsd_asda_a2 afsd_config afsd_recorder)

add_subdirectory(dem)

add_executable(afsd-feederd afsd_feederd.cpp)
target_compile_definitions(afsd-feederd PRIVATE AFSD_VERSION="${PROJECT_VERSION}")
target_link_libraries(afsd-feederd PRIVATE afsd_daemon afsd_dem_service afsd_sim_drives afsd_systemd afsd_journal CLI11::CLI11 spdlog::spdlog)
