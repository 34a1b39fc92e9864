# One library target per model layer. Includes are relative to models/:
#   #include "core/attitude.hpp", "earth/earth.hpp", "nav/strapdown.hpp", ...

add_library(navmc_core
  core/time.cpp
  core/attitude.cpp
  core/random.cpp
  core/state_layout.cpp
  core/text_file.cpp)
target_include_directories(navmc_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(navmc_core PUBLIC Eigen3::Eigen Random123::Random123)
navmc_target_options(navmc_core)

add_library(navmc_earth
  earth/earth.cpp)
target_link_libraries(navmc_earth PUBLIC navmc_core)
navmc_target_options(navmc_earth)

add_library(navmc_nav
  nav/strapdown.cpp
  nav/inverse_ins.cpp
  nav/error_state.cpp
  nav/nav_state.cpp
  nav/measurement.cpp
  nav/aiding_error.cpp
  nav/ins_estimator.cpp
  nav/ins_filter.cpp
  nav/ins_ukf.cpp
  nav/estimators.cpp
  nav/navigators.cpp
  nav/egi_tightly_coupled.cpp
  nav/sensor_mount.cpp
  nav/fix_source.cpp
  nav/egi_statistical.cpp
  nav/coarse_alignment.cpp)
target_link_libraries(navmc_nav PUBLIC navmc_earth navmc_gnss PRIVATE Boost::headers)
navmc_target_options(navmc_nav)

add_library(navmc_imu
  imu/error_model.cpp
  imu/grades.cpp)
target_link_libraries(navmc_imu PUBLIC navmc_earth)
navmc_target_options(navmc_imu)

add_library(navmc_aircraft
  aircraft/kinematic_trajectory.cpp
  aircraft/f16_data.cpp
  aircraft/f16_model.cpp
  aircraft/f16_trim.cpp
  aircraft/dryden.cpp
  aircraft/vibration.cpp
  aircraft/six_dof.cpp
  aircraft/autopilot.cpp
  aircraft/flight.cpp
  aircraft/flight_trim.cpp
  aircraft/ground_sway.cpp)
target_link_libraries(navmc_aircraft PUBLIC navmc_earth)
navmc_target_options(navmc_aircraft)

add_library(navmc_gnss
  gnss/gps_time.cpp
  gnss/ephemeris.cpp
  gnss/rinex_nav.cpp
  gnss/sp3.cpp
  gnss/atmosphere.cpp
  gnss/receiver_clock.cpp
  gnss/broadcast.cpp
  gnss/builtin_constellation.cpp
  gnss/sky.cpp
  gnss/measurements.cpp
  gnss/ranging.cpp
  gnss/pvt.cpp
  gnss/orbit_check.cpp
  gnss/gnss_events.cpp
  gnss/gnss_fix_source.cpp)
target_link_libraries(navmc_gnss PUBLIC navmc_earth)
navmc_target_options(navmc_gnss)
