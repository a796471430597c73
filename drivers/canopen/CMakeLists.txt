# afsd_canopen: CiA 301 (NMT, SDO, PDO, SYNC, EMCY, heartbeat) and the master. Knows CAN only.
add_library(afsd_canopen
  protocol.cpp
  pdo.cpp
  master.cpp
)
target_link_libraries(afsd_canopen PUBLIC afsd_can)
