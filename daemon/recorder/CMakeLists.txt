# afsd_recorder: the flight recorder and the event log (docs/recorder.md), with their own writer
# threads; the loop hands them records through wait-free rings and queues.
add_library(afsd_recorder flight_recorder.cpp event_log.cpp atomic_file.cpp time_text.cpp)
target_include_directories(afsd_recorder PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_recorder PUBLIC afsd_rt afsd_canopen afsd_dds nlohmann_json::nlohmann_json spdlog::spdlog)
