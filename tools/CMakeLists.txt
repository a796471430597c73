# Command-line programs for engineers at the rig.
add_executable(afsd-model afsd_model.cpp)
target_link_libraries(afsd-model PRIVATE afsd_models afsd_config CLI11::CLI11 nlohmann_json::nlohmann_json)
