# afsd_idl: the DDS topic types. fastddsgen generates the C++ at build time into the build tree;
# nothing generated is committed. Headers are included as "idl/<name>.h" / "idl/<name>PubSubTypes.h".
set(AFSD_IDL_NAMES common drive feeder dem alarm health command)
# common.idl holds only enumerations, so fastddsgen emits no PubSubTypes for it.
set(AFSD_IDL_TOPIC_NAMES drive feeder dem alarm health command)

set(AFSD_IDL_GEN_ROOT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(AFSD_IDL_GEN_DIR ${AFSD_IDL_GEN_ROOT}/idl)

set(idl_files "")
set(gen_sources "")
set(gen_headers "")
foreach(name IN LISTS AFSD_IDL_NAMES)
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND gen_sources ${AFSD_IDL_GEN_DIR}/${name}.cxx)
  list(APPEND gen_headers ${AFSD_IDL_GEN_DIR}/${name}.h)
endforeach()
foreach(name IN LISTS AFSD_IDL_TOPIC_NAMES)
  list(APPEND gen_sources ${AFSD_IDL_GEN_DIR}/${name}PubSubTypes.cxx)
  list(APPEND gen_headers ${AFSD_IDL_GEN_DIR}/${name}PubSubTypes.h)
endforeach()

# One invocation for all files: the includes (common.idl) resolve against this folder.
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AFSD_IDL_GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${AFSD_IDL_GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_files}
  DEPENDS ${idl_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "fastddsgen: generating the afsd DDS types"
  JOB_POOL fastddsgen
  VERBATIM)

add_library(afsd_idl ${gen_sources} ${gen_headers})
target_include_directories(afsd_idl PUBLIC ${AFSD_IDL_GEN_ROOT})
target_link_libraries(afsd_idl PUBLIC fastrtps fastcdr)

# The ROS 2 interface package afsd (msg/*.idl, package.xml, CMakeLists.txt) from the same IDL, for a
# ROS 2 workspace to build (docs/dds-interop.md); installed with the documentation.
set(AFSD_ROS2_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros2/afsd)
add_custom_command(
  OUTPUT ${AFSD_ROS2_PACKAGE_DIR}/package.xml
  COMMAND ${CMAKE_COMMAND} -DIDL_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT_DIR=${CMAKE_BINARY_DIR}/ros2
          -P ${CMAKE_CURRENT_SOURCE_DIR}/ros2/ros2-interfaces.cmake
  DEPENDS ${idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/ros2/ros2-interfaces.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/ros2/package.xml ${CMAKE_CURRENT_SOURCE_DIR}/ros2/CMakeLists.txt
  COMMENT "ROS 2 interface package afsd from idl/"
  VERBATIM)
add_custom_target(afsd_ros2_interfaces ALL DEPENDS ${AFSD_ROS2_PACKAGE_DIR}/package.xml)
