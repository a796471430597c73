# afsd_dds: the daemon's DDS bridge (participant, topics, QoS, publisher thread, command subscriber)
# and the topic/QoS definitions the tools share with it.
add_library(afsd_dds
  convert.cpp
  dds_bridge.cpp
  samples.cpp
  shm_cleaner.cpp
  topics.cpp
)
target_include_directories(afsd_dds PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dds PUBLIC afsd_idl afsd_config afsd_control afsd_rt fastrtps Threads::Threads PRIVATE spdlog::spdlog)
