# Core: attitude, time, random numbers.
navmc_add_test(core_test SOURCES attitude_test.cpp time_test.cpp random_test.cpp LIBS navmc_core Boost::headers)
