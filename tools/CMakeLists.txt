# Command-line programs for engineers at the rig.
add_executable(afsd-model afsd_model.cpp)
target_link_libraries(afsd-model PRIVATE afsd_models afsd_config CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(afsd-monitor afsd_monitor.cpp monitor_json.cpp)
target_link_libraries(afsd-monitor PRIVATE afsd_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(afsd-cmd afsd_cmd.cpp)
target_link_libraries(afsd-cmd PRIVATE afsd_dds CLI11::CLI11)
add_executable(afsd-dem afsd-dem/main.cpp afsd-dem/run_case.cpp)
target_link_libraries(afsd-dem PRIVATE afsd_dem_io CLI11::CLI11 nlohmann_json::nlohmann_json)
