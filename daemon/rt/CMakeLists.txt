# afsd_rt: timing, statistics and hand-off primitives (triple buffer, seqlock, SPSC queue) for the
# real-time loop.
add_library(afsd_rt realtime_setup.cpp)
target_include_directories(afsd_rt PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_rt PUBLIC Threads::Threads)
