# Command-line programs for engineers at the rig.
# afsd_plot: the cairo drawing helpers (axes, frame, legend, PNG/SVG/PDF output) of afsd-plot and
# afsd-model's figures; afsd_feeder_figures: the operating map and the MFR curves, drawn from the model.
add_library(afsd_plot plot/axis.cpp plot/canvas.cpp)
target_include_directories(afsd_plot PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_plot PUBLIC PkgConfig::CAIRO)
add_library(afsd_feeder_figures plot/feeder_figures.cpp)
target_link_libraries(afsd_feeder_figures PUBLIC afsd_plot afsd_models)
add_executable(afsd-model afsd_model.cpp)
target_link_libraries(afsd-model PRIVATE afsd_models afsd_config afsd_feeder_figures CLI11::CLI11
                      nlohmann_json::nlohmann_json)
# afsd_dds_tools: what the DDS tools share: every topic read (rig_readers), the samples as
# afsd-monitor --json writes them (monitor_json), commands sent and their replies (command_client).
add_library(afsd_dds_tools rig_readers.cpp monitor_json.cpp command_client.cpp)
target_include_directories(afsd_dds_tools PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dds_tools PUBLIC afsd_dds nlohmann_json::nlohmann_json)
add_executable(afsd-monitor afsd_monitor.cpp)
target_link_libraries(afsd-monitor PRIVATE afsd_dds_tools afsd_config afsd_recorder CLI11::CLI11)
# afsd_replay: the candump log reader and the replay engine of afsd-replay (a library for the tests).
add_library(afsd_replay replay/candump_log.cpp replay/replayer.cpp)
target_include_directories(afsd_replay PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_replay PUBLIC afsd_daemon afsd_sim_drives)
add_executable(afsd-replay afsd_replay.cpp)
target_link_libraries(afsd-replay PRIVATE afsd_replay afsd_recorder CLI11::CLI11 nlohmann_json::nlohmann_json)
# afsd_sdo_args: afsd-cmd's commissioning arguments (a library for the tests).
add_library(afsd_sdo_args sdo_args.cpp)
target_include_directories(afsd_sdo_args PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_sdo_args PUBLIC afsd_dds afsd_asda_a2)
add_executable(afsd-cmd afsd_cmd.cpp)
target_link_libraries(afsd-cmd PRIVATE afsd_dds_tools afsd_config afsd_sdo_args CLI11::CLI11)
add_executable(afsd-dem afsd-dem/main.cpp afsd-dem/run_case.cpp afsd-dem/feeder.cpp afsd-dem/worker.cpp
                        afsd-dem/sweep.cpp)
target_link_libraries(afsd-dem PRIVATE afsd_dem_io afsd_dem_service CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(afsd-sim-drive afsd_sim_drive.cpp)
target_link_libraries(afsd-sim-drive PRIVATE afsd_sim_drives CLI11::CLI11)
add_executable(afsd-plot afsd_plot.cpp)
target_link_libraries(afsd-plot PRIVATE afsd_config afsd_plot CLI11::CLI11)
add_subdirectory(web)
# afsd-cyclone-client: the daemon from Eclipse Cyclone DDS (docs/dds-interop.md), a test peer built
# with the tests and not installed; Cyclone's idlc compiles idl/ to C at build time.
if(AFSD_BUILD_TESTS)
  add_subdirectory(cyclone-client)
endif()
