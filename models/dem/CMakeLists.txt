# afsd_dem: the DEM engine core (pure computation; its only threads are the engine's own workers).
add_library(afsd_dem
  material.cpp
  size_distribution.cpp
  walls.cpp
  thread_pool.cpp
  engine.cpp
  insertion.cpp
  scenarios.cpp
  feeder_case.cpp
  plateau.cpp
)
target_include_directories(afsd_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_dem PUBLIC Threads::Threads)
# The engine never reads errno; without -fno-math-errno every sqrt carries a branch to set it.
# Nor does it read the floating-point exception flags: with -ftrapping-math the compiler keeps
# arithmetic that could raise one out of the selects of the contact law, and the force loop does not
# vectorise (values are the same either way). ISO mode turns off contraction into fused
# multiply-adds, which the x86-64-v3 and v4 clones of the step loops (engine.cpp) are there for.
target_compile_options(afsd_dem PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=fast)

# afsd_dem_io: files in and out (STL, VTK, checkpoints, case files). Never called from the step loop.
add_library(afsd_dem_io
  io/stl.cpp
  io/vtk.cpp
  io/checkpoint.cpp
  io/case_file.cpp
  io/feeder_cache.cpp
)
target_link_libraries(afsd_dem_io PUBLIC afsd_dem afsd_yaml)
