afsd_add_gtest(test_control LABEL unit
  SOURCES test_control_policy.cpp test_jam_supervisor.cpp
  LIBS afsd_control)
afsd_add_gtest(test_rt LABEL unit
  SOURCES test_rt.cpp
  LIBS afsd_rt)
afsd_add_gtest(test_systemd LABEL unit
  SOURCES test_systemd.cpp
  LIBS afsd_systemd)
