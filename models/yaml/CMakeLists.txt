# afsd_yaml: strict reading of YAML files (type, range and unknown-key checks; errors located at
# FILE:LINE: key). The configuration (config/) and the DEM case files (models/dem/io) both read
# through it, so it sits below both.
add_library(afsd_yaml yaml_reader.cpp)
target_include_directories(afsd_yaml PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_yaml PUBLIC yaml-cpp)
