# Google Benchmark programs. Run: build/tools/bench/navmc_bench
add_executable(navmc_bench bench_strapdown.cpp)
target_link_libraries(navmc_bench PRIVATE navmc_imu navmc_aircraft benchmark::benchmark benchmark::benchmark_main)
navmc_target_options(navmc_bench)
