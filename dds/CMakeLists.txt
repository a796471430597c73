# afsd_dds: the DDS layer the daemon and the tools (afsd-monitor, afsd-cmd, afsd-dem worker) share:
# topic names, QoS and participant creation (topics), the plain fixed-size samples (samples) and
# their conversion to and from the idl/ types (convert). No configuration: callers pass the domain
# and profile. The samples reuse the control policy's ClampReason (daemon/control, pure).
add_library(afsd_dds
  convert.cpp
  samples.cpp
  topics.cpp
)
target_include_directories(afsd_dds PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dds PUBLIC afsd_idl afsd_control fastrtps)
