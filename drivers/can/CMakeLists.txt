# afsd_can: CAN frames and buses (SocketCAN, the in-process bus). No CANopen, no config.
add_library(afsd_can
  can_bus.cpp
  socketcan_bus.cpp
  can_link.cpp
  in_process_bus.cpp
)
target_include_directories(afsd_can PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_can PUBLIC Threads::Threads)
