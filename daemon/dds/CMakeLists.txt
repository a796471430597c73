# afsd_dds_bridge: the daemon's DDS side on top of the DDS layer (dds/): one participant, the
# publisher thread, the command subscriber, telemetry decimation and the stale shared-memory cleanup.
add_library(afsd_dds_bridge
  dds_bridge.cpp
  shm_cleaner.cpp
)
target_include_directories(afsd_dds_bridge PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dds_bridge PUBLIC afsd_dds afsd_config afsd_rt Threads::Threads PRIVATE spdlog::spdlog)
