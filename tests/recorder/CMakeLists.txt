afsd_add_gtest(test_recorder LABEL unit
  SOURCES test_overwrite_ring.cpp test_flight_recorder.cpp test_event_log.cpp test_time_text.cpp test_frame_tap.cpp
  LIBS afsd_recorder afsd_replay)
afsd_add_gtest(test_replay LABEL unit
  SOURCES test_replay.cpp
  LIBS afsd_replay afsd_recorder)
