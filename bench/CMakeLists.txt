# Benchmarks (Google Benchmark). Each compares against a baseline in the same run; see bench/README.md.
add_executable(bench_feeder_model bench_feeder_model.cpp)
target_link_libraries(bench_feeder_model PRIVATE afsd_models benchmark::benchmark)
