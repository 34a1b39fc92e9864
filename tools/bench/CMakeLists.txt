# Google Benchmark programs. Run: build/tools/bench/navmc_bench
add_executable(navmc_bench bench_strapdown.cpp bench_random.cpp bench_imu.cpp bench_filter.cpp bench_campaign.cpp bench_gnss.cpp bench_aircraft.cpp
  bench_accumulators.cpp)
target_link_libraries(navmc_bench PRIVATE navmc_engine navmc_nav navmc_imu navmc_aircraft navmc_analysis benchmark::benchmark benchmark::benchmark_main)
navmc_target_options(navmc_bench)
target_compile_definitions(navmc_bench PRIVATE NAVMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
