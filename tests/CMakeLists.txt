include(GoogleTest)

# One test executable per model layer; ctest discovers every TEST within.
function(navmc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    NAVMC_SHARED_DATA_DIR="${NAVMC_SHARED_DATA_DIR}")
  navmc_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

navmc_add_test(core_test SOURCES attitude_test.cpp time_test.cpp random_test.cpp LIBS navmc_core Boost::headers)
navmc_add_test(earth_test SOURCES earth_test.cpp LIBS navmc_earth GeographicLib::GeographicLib)
navmc_add_test(nav_test SOURCES strapdown_test.cpp LIBS navmc_imu navmc_aircraft)
navmc_add_test(imu_test SOURCES imu_error_test.cpp LIBS navmc_imu navmc_analysis)
navmc_add_test(analysis_test SOURCES allan_test.cpp LIBS navmc_analysis Boost::headers)
navmc_add_test(io_test SOURCES hdf5_test.cpp LIBS navmc_io)
navmc_add_test(aircraft_test SOURCES kinematic_trajectory_test.cpp LIBS navmc_aircraft navmc_imu)

add_test(NAME cli_smoke COMMAND navmc --version)
set_tests_properties(cli_smoke PROPERTIES PASS_REGULAR_EXPRESSION "navmc [0-9]+\\.[0-9]+\\.[0-9]+")

# The command-line program: version, the demo's figures, and exit code 2 on bad input.
add_test(NAME cli_demo_json COMMAND navmc demo --json)
set_tests_properties(cli_demo_json PROPERTIES PASS_REGULAR_EXPRESSION "\"closure\": \\{\"final_pos_m\": ")
add_test(NAME cli_bad_preset_exits_2
         COMMAND sh -c "\"$0\" demo --preset no_such_preset; test $? -eq 2" $<TARGET_FILE:navmc>)
add_test(NAME cli_bad_rate_exits_2
         COMMAND sh -c "\"$0\" demo --rate-hz 3; test $? -eq 2" $<TARGET_FILE:navmc>)
add_test(NAME cli_unknown_option_exits_2
         COMMAND sh -c "\"$0\" demo --no-such-option; test $? -eq 2" $<TARGET_FILE:navmc>)

# The static Allan experiment over every preset (a few seconds each in Release).
navmc_add_test(imu_allan_test SOURCES imu_allan_test.cpp LIBS navmc_engine)

# navmc imu: presets, the Allan experiment's JSON, its HDF5 file read by the plotting script.
add_test(NAME cli_imu_presets_json COMMAND navmc imu presets --json)
set_tests_properties(cli_imu_presets_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"name\": \"navigation\".*\"name\": \"consumer\"")
add_test(NAME cli_imu_allan_json COMMAND navmc imu allan --grade tactical_rlg --hours 0.2 --json)
set_tests_properties(cli_imu_allan_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"gyro\": {\"arw_deg_per_rt_h\": {\"configured\": [0-9.e-]+, \"estimated\": \\[.*\"bias_instability_ug\"")
add_test(NAME cli_imu_allan_unknown_grade_exits_2
         COMMAND sh -c "\"$0\" imu allan --grade tactical_memz; test $? -eq 2" $<TARGET_FILE:navmc>)
set(NAVMC_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py, numpy and matplotlib (Debian's)")
add_test(NAME cli_imu_allan_h5_and_plot
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" imu allan --grade consumer --hours 0.2 -o \"$d/a.h5\" >/dev/null; \"$1\" \"$2\" \"$d/a.h5\" -o \"$d/a.png\" >/dev/null; test -s \"$d/a.png\"; \"$0\" imu allan --grade consumer --hours 0.2 -o \"$d/a.h5\" >/dev/null 2>&1 && exit 1; exit 0"
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR}/tools/plot_allan.py)
navmc_add_test(nav_sources_test SOURCES nav_sources_test.cpp LIBS navmc_nav)
navmc_add_test(filter_test SOURCES error_state_test.cpp LIBS navmc_nav)
navmc_add_test(filter_consistency_test SOURCES filter_consistency_test.cpp
               LIBS navmc_nav navmc_imu navmc_aircraft navmc_analysis)
navmc_add_test(paper_case_test SOURCES paper_case_test.cpp LIBS navmc_engine)
# The main job's JSON is valid and carries the figures it claims.
add_test(NAME cli_demo_json_figures
         COMMAND sh -c "\"$0\" demo --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); assert d['closure']['final_pos_m'] < 1e-3, d; p = d['paper_case']; assert p['radar_position_rms_m'] < p['egi_position_rms_m'], p; assert p['min_fraction_inside_3sigma'] >= 0.99, p\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON})
navmc_add_test(consistency_stats_test SOURCES consistency_stats_test.cpp LIBS navmc_analysis Boost::headers)
navmc_add_test(dispersion_test SOURCES dispersion_test.cpp LIBS navmc_engine)
navmc_add_test(toml_reader_test SOURCES toml_reader_test.cpp LIBS navmc_engine)
