afsd_add_gtest(test_control LABEL unit
  SOURCES test_control_policy.cpp test_jam_supervisor.cpp
  LIBS afsd_control)
afsd_add_gtest(test_rt LABEL unit
  SOURCES test_rt.cpp
  LIBS afsd_rt)
afsd_add_gtest(test_systemd LABEL unit
  SOURCES test_systemd.cpp
  LIBS afsd_systemd)
add_test(NAME SystemdUnit.VerifiesClean
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/verify-unit.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(SystemdUnit.VerifiesClean PROPERTIES LABELS integration)
