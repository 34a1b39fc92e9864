cmake_minimum_required(VERSION 3.25)
project(navmc VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Monte Carlo campaign engine for integrated GPS/INS navigation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NAVMC_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(NAVMC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(NAVMC_BUILD_BENCH "Build the Google Benchmark programs in tools/bench" ON)
set(NAVMC_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Reference data (shared/data); tests that need it skip when it is absent")

# Link-time optimization in optimized builds: the hot paths cross library boundaries
# (strapdown -> gravity -> attitude). It does not change floating-point semantics.
# NAVMC_LTO=OFF skips it (the sanitizer preset: a whole-program link of the engine under ASan
# costs 5-10 minutes per executable on two cores, and buys a sanitizer run nothing).
option(NAVMC_LTO "Link-time optimization in optimized builds" ON)
include(CheckIPOSupported)
check_ipo_supported(RESULT NAVMC_IPO_SUPPORTED OUTPUT _navmc_ipo_msg LANGUAGES CXX)
if(NAVMC_IPO_SUPPORTED AND NAVMC_LTO)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELWITHDEBINFO ON)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(NavmcOptions)
include(NavmcDependencies)
include(NavmcVersion)

add_subdirectory(models)
add_subdirectory(analysis)
add_subdirectory(engine)
add_subdirectory(tools)
add_subdirectory(tools/fuzz)  # fuzz targets and their mutation drivers (NAVMC_BUILD_FUZZ, NAVMC_FUZZ_ENGINE)

if(NAVMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
