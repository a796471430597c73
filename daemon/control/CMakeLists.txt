# afsd_control: the control policy and the jam supervisor, pure computation the RT loop calls.
add_library(afsd_control
  control_policy.cpp
  jam_supervisor.cpp
)
target_include_directories(afsd_control PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_control PUBLIC afsd_models)
