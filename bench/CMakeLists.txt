# Benchmarks (Google Benchmark). Each compares against a baseline in the same run; the run-*.sh scripts run them.
add_executable(bench_feeder_model bench_feeder_model.cpp)
target_link_libraries(bench_feeder_model PRIVATE afsd_models benchmark::benchmark)
add_executable(bench_master_cycle bench_master_cycle.cpp)
target_link_libraries(bench_master_cycle PRIVATE afsd_sim_drives afsd_recorder benchmark::benchmark)
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE afsd_dem benchmark::benchmark)
