# afsd_models: pure computation (no I/O, no threads). The daemon, the tools and the tests share it.
add_library(afsd_models
  feeder/feeder_model.cpp
  feeder/calibration.cpp
  feeder/mfr_fit.cpp
  feeder/rf_fit.cpp
)
target_include_directories(afsd_models PUBLIC ${CMAKE_SOURCE_DIR})
add_subdirectory(yaml)
add_subdirectory(dem)
