# What runs campaigns and experiments, and the only layer that touches files.
# Includes: #include "engine/io/hdf5.hpp", "engine/imu_allan.hpp"
add_library(navmc_io
  io/hdf5.cpp)
target_include_directories(navmc_io PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_io PUBLIC HDF5::HDF5)
navmc_target_options(navmc_io)

add_library(navmc_engine
  campaign_checks.cpp
  campaign_describe.cpp
  campaign_overrides.cpp
  campaign_params.cpp
  campaign_read.cpp
  campaign_satellites.cpp
  campaign_spec.cpp
  dispersion.cpp
  imu_allan.cpp
  paper_case.cpp
  pipeline.cpp
  navigator_factory.cpp
  results.cpp
  runner.cpp
  summary.cpp
  toml_reader.cpp)
target_include_directories(navmc_engine PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_engine PUBLIC navmc_imu navmc_gnss navmc_analysis navmc_aircraft navmc_io
  tomlplusplus::tomlplusplus TBB::tbb)
navmc_target_options(navmc_engine)
