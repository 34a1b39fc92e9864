include(GoogleTest)

# Tests by layer: each folder holds the tests of one model layer (see tests/README.md).

# The shared test headers (support/: test_support.hpp, test_data.hpp, allocation_counter.hpp),
# included by name from every test target.
add_library(navmc_test_support INTERFACE)
target_include_directories(navmc_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")

# One test executable per model layer; ctest discovers every TEST within, labelled with the
# layer's folder (ctest -L nav).
function(navmc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} navmc_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    NAVMC_SHARED_DATA_DIR="${NAVMC_SHARED_DATA_DIR}"
    NAVMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  navmc_target_options(${name})
  get_filename_component(layer "${CMAKE_CURRENT_SOURCE_DIR}" NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${layer})
endfunction()

set(NAVMC_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py, numpy and matplotlib (Debian's)")

add_subdirectory(core)
add_subdirectory(earth)
add_subdirectory(nav)
add_subdirectory(imu)
add_subdirectory(gnss)
add_subdirectory(aircraft)
add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(engine)
add_subdirectory(cli)
add_subdirectory(golden)
add_subdirectory(fuzz)
