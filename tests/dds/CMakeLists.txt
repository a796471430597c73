# DDS layer: the hand-off queue, decimation, shm cleanup and config (unit), and real Fast DDS
# participants in-process and the tools as processes (integration). Each test uses its own domain ID.
afsd_add_gtest(test_dds_units LABEL unit
  SOURCES test_spsc_queue.cpp test_decimator.cpp test_shm_cleaner.cpp test_dds_config.cpp test_checked_type.cpp
  LIBS afsd_dds_bridge)
afsd_add_gtest(test_dds_bridge LABEL integration
  SOURCES test_dds_bridge.cpp
  LIBS afsd_dds_bridge)
afsd_add_gtest(test_dds_tools LABEL integration
  SOURCES test_dds_tools.cpp
  LIBS afsd_dds_bridge nlohmann_json::nlohmann_json)
add_dependencies(test_dds_tools afsd-monitor afsd-cmd)
afsd_add_gtest(test_dds_security LABEL integration
  SOURCES test_dds_security.cpp
  LIBS afsd_dds_bridge)
add_dependencies(test_dds_security afsd-monitor afsd-cmd)
# The shipped default profile against a participant in another network namespace (root: ip netns).
afsd_add_gtest(test_dds_host_only LABEL integration
  SOURCES test_dds_host_only.cpp
  LIBS afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_dds_host_only afsd-feederd afsd-cmd afsd-monitor)
