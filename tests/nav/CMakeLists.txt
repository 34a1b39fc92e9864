# Navigation: strapdown mechanisation, the error-state filter, navigation sources, and the
# filter's consistency against Monte Carlo.
navmc_add_test(nav_test SOURCES strapdown_test.cpp LIBS navmc_nav navmc_aircraft)
navmc_add_test(nav_sources_test SOURCES nav_sources_test.cpp LIBS navmc_nav)
navmc_add_test(filter_test SOURCES error_state_test.cpp LIBS navmc_nav)
navmc_add_test(filter_consistency_test SOURCES filter_consistency_test.cpp
               LIBS navmc_nav navmc_imu navmc_aircraft navmc_analysis)
# The navigator architecture: state layouts, ⊞/⊟, the unscented filter against the extended one.
navmc_add_test(navigator_test SOURCES navigator_test.cpp LIBS navmc_nav)
# The tightly coupled EGI's measurement models, clock states, channel restarts and gate.
navmc_add_test(tightly_coupled_test SOURCES tightly_coupled_test.cpp LIBS navmc_nav navmc_gnss)
# The radar station's structural modes and the gust forcing them as filter states.
navmc_add_test(station_modes_test SOURCES station_modes_test.cpp LIBS navmc_nav)
# Ground alignment: analytic coarse alignment (levelling, gyrocompassing, its predicted
# covariance) against exact increments, known biases, a Monte Carlo of every IMU grade and a
# swaying base (aircraft/ground_sway).
navmc_add_test(coarse_alignment_test SOURCES coarse_alignment_test.cpp
               LIBS navmc_nav navmc_imu navmc_aircraft Boost::headers)
