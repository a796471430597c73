# afsd_systemd: sd_notify READY / WATCHDOG / STATUS and the watchdog supervisor thread.
add_library(afsd_systemd notifier.cpp)
target_include_directories(afsd_systemd PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_systemd PUBLIC PkgConfig::SYSTEMD Threads::Threads)

# afsd_journal: the daemon's log to journald (priorities, alarm fields), or stderr off systemd.
add_library(afsd_journal journal.cpp)
target_link_libraries(afsd_journal PUBLIC afsd_systemd afsd_dds spdlog::spdlog)
