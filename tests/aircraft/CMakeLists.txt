# Aircraft truth: the kinematic trajectory; the 6-DOF truth (issue 7): the F-16 model and trim,
# Dryden turbulence, vibration, the 6-DOF integration and the autopilot.
navmc_add_test(aircraft_test SOURCES kinematic_trajectory_test.cpp LIBS navmc_aircraft navmc_imu)
navmc_add_test(f16_test SOURCES f16_test.cpp LIBS navmc_aircraft)
navmc_add_test(dryden_test SOURCES dryden_test.cpp LIBS navmc_aircraft Boost::headers)
navmc_add_test(vibration_test SOURCES vibration_test.cpp LIBS navmc_aircraft)
navmc_add_test(six_dof_test SOURCES six_dof_test.cpp LIBS navmc_aircraft navmc_imu)
navmc_add_test(autopilot_test SOURCES autopilot_test.cpp LIBS navmc_aircraft)
# The parked aircraft's truth with base sway (ground alignment, issue 18), through the inverse INS
# and the strapdown.
navmc_add_test(ground_sway_test SOURCES ground_sway_test.cpp LIBS navmc_aircraft navmc_nav)
