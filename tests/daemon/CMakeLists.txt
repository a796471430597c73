afsd_add_gtest(test_control LABEL unit
  SOURCES test_control_policy.cpp test_jam_supervisor.cpp
  LIBS afsd_control)
afsd_add_gtest(test_rt LABEL unit
  SOURCES test_rt.cpp
  LIBS afsd_rt)
afsd_add_gtest(test_systemd LABEL unit
  SOURCES test_systemd.cpp
  LIBS afsd_systemd)
afsd_add_gtest(test_daemon_closed_loop LABEL integration
  SOURCES test_daemon_closed_loop.cpp
  LIBS afsd_models nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(test_daemon_closed_loop afsd-feederd afsd-cmd afsd-monitor)
