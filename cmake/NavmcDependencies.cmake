# All dependencies are Debian packages (tools/packages.txt); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED CONFIG)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED CONFIG COMPONENTS headers)

# libgeographiclib-dev ships a find module, not a config package.
find_path(NAVMC_GEOGRAPHICLIB_MODULE_DIR FindGeographicLib.cmake
          PATHS /usr/share/cmake/geographiclib /usr/local/share/cmake/geographiclib
          NO_DEFAULT_PATH)
if(NAVMC_GEOGRAPHICLIB_MODULE_DIR)
  list(APPEND CMAKE_MODULE_PATH "${NAVMC_GEOGRAPHICLIB_MODULE_DIR}")
endif()
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${GeographicLib_LIBRARIES}")
endif()

# Random123 is header-only and has no CMake package.
find_path(NAVMC_RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(navmc_random123 INTERFACE)
target_include_directories(navmc_random123 SYSTEM INTERFACE "${NAVMC_RANDOM123_INCLUDE_DIR}")
add_library(Random123::Random123 ALIAS navmc_random123)

# MPI for navmc run --mpi (Debian's libopenmpi-dev; tools/setup installs it). Without one the
# build still works and --mpi is refused with what to install.
option(NAVMC_WITH_MPI "Build navmc run --mpi" ON)
if(NAVMC_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(NOT MPI_CXX_FOUND)
  message(STATUS "navmc: no MPI found: navmc run --mpi will be refused (install libopenmpi-dev)")
endif()

if(NAVMC_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
endif()
if(NAVMC_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
endif()
