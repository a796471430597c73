# afsd_dem_service: the daemon's DEM twin (background thread, calibration, remote workers over DDS)
# and the runner `afsd-dem worker` shares with it.
add_library(afsd_dem_service
  dem_runner.cpp
  dem_service.cpp
  remote_runner.cpp
)
target_include_directories(afsd_dem_service PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dem_service PUBLIC afsd_daemon afsd_dem_io afsd_dds_bridge PRIVATE spdlog::spdlog)
