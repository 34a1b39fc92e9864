# What runs campaigns and experiments, and the only layer that touches files.
# Includes: #include "engine/io/hdf5.hpp", "engine/imu_allan.hpp"
add_library(navmc_io
  io/durable.cpp
  io/hdf5.cpp
  io/probe.cpp)
target_include_directories(navmc_io PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_io PUBLIC HDF5::HDF5 Boost::headers)
navmc_target_options(navmc_io)

# Campaign files compiled in (engine/builtin_campaigns.hpp), regenerated when they change.
set(NAVMC_BUILTIN_CAMPAIGN_FILES paper_case_kinematic)
set(NAVMC_BUILTIN_CAMPAIGNS "")
foreach(name IN LISTS NAVMC_BUILTIN_CAMPAIGN_FILES)
  set(path "${PROJECT_SOURCE_DIR}/campaigns/${name}.toml")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${path}")
  file(READ "${path}" text)
  string(FIND "${text}" ")navmc_toml\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${path} contains the raw-string delimiter )navmc_toml\"")
  endif()
  string(APPEND NAVMC_BUILTIN_CAMPAIGNS "      {\"${name}\", R\"navmc_toml(${text})navmc_toml\"},\n")
endforeach()
configure_file(builtin_campaigns.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/builtin_campaigns.cpp" @ONLY)

add_library(navmc_engine
  "${CMAKE_CURRENT_BINARY_DIR}/builtin_campaigns.cpp"
  campaign_checks.cpp
  campaign_describe.cpp
  campaign_overrides.cpp
  campaign_params.cpp
  campaign_read.cpp
  campaign_limits.cpp
  campaign_satellites.cpp
  campaign_spec.cpp
  dispersion.cpp
  groups.cpp
  imu_allan.cpp
  pipeline.cpp
  navigator_factory.cpp
  results.cpp
  run_set.cpp
  runner.cpp
  summary.cpp
  toml_reader.cpp)
target_include_directories(navmc_engine PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_engine PUBLIC navmc_nav navmc_imu navmc_gnss navmc_analysis navmc_aircraft navmc_io
  tomlplusplus::tomlplusplus TBB::tbb)
navmc_target_options(navmc_engine)
