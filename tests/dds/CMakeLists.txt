# DDS layer: the hand-off queue, decimation, shm cleanup and config (unit), and real Fast DDS
# participants in-process and the tools as processes (integration). Each test uses its own domain ID.
afsd_add_gtest(test_dds_units LABEL unit
  SOURCES test_spsc_queue.cpp test_decimator.cpp test_shm_cleaner.cpp test_dds_config.cpp test_checked_type.cpp
          test_wire_names.cpp
  LIBS afsd_dds_bridge)
target_compile_definitions(test_dds_units PRIVATE AFSD_ROS2_PACKAGE_DIR="${CMAKE_BINARY_DIR}/ros2/afsd")
add_dependencies(test_dds_units afsd_ros2_interfaces)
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
# Eclipse Cyclone DDS against the daemon (tools/cyclone-client, docs/dds-interop.md).
afsd_add_gtest(test_cyclone_interop LABEL integration
  SOURCES test_cyclone_interop.cpp
  LIBS afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_cyclone_interop afsd-feederd afsd-monitor afsd-cyclone-client)
# dds.ros2_naming: a plain Fast DDS reader on types fastddsgen -typeros2 generates here from idl/
# (the ROS 2 type names), built apart from afsd_idl, whose C++ names they share.
set(ros2_types_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2-types)
set(ros2_types ${ros2_types_dir}/common.cxx ${ros2_types_dir}/feeder.cxx ${ros2_types_dir}/feederPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${ros2_types}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ros2_types_dir}
  COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${ros2_types_dir} -I ${CMAKE_SOURCE_DIR}/idl
          ${CMAKE_SOURCE_DIR}/idl/common.idl ${CMAKE_SOURCE_DIR}/idl/feeder.idl
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/common.idl ${CMAKE_SOURCE_DIR}/idl/feeder.idl
  COMMENT "fastddsgen -typeros2: the setpoint type under its ROS 2 name"
  JOB_POOL fastddsgen
  VERBATIM)
add_library(afsd_test_ros2_types STATIC ${ros2_types})
target_include_directories(afsd_test_ros2_types PUBLIC ${ros2_types_dir})
target_link_libraries(afsd_test_ros2_types PUBLIC fastrtps fastcdr)
afsd_add_gtest(test_dds_ros2_naming LABEL integration
  SOURCES test_dds_ros2_naming.cpp
  LIBS afsd_test_ros2_types afsd_models afsd_config nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_dds_ros2_naming afsd-feederd afsd-cmd)
