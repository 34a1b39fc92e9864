add_executable(navmc navmc/main.cpp navmc/cmd_demo.cpp navmc/cmd_imu.cpp navmc/cmd_validate.cpp navmc/cmd_run.cpp navmc/cmd_gnss.cpp navmc/cmd_aircraft.cpp
  navmc/cmd_export.cpp navmc/cmd_sensitivity.cpp navmc/results_input.cpp navmc/summary_format.cpp navmc/cmd_compare.cpp)
target_include_directories(navmc PRIVATE "${CMAKE_BINARY_DIR}/generated")
target_link_libraries(navmc PRIVATE navmc_engine navmc_io navmc_analysis CLI11::CLI11)
add_dependencies(navmc navmc_version)
navmc_target_options(navmc)

if(NAVMC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
