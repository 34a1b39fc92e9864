# Analysis: Allan variance, consistency statistics (NEES/NIS bounds), sensitivity statistics.
navmc_add_test(analysis_test SOURCES allan_test.cpp LIBS navmc_analysis Boost::headers)
navmc_add_test(consistency_stats_test SOURCES consistency_stats_test.cpp LIBS navmc_analysis Boost::headers)
navmc_add_test(exact_sum_test SOURCES exact_sum_test.cpp LIBS navmc_analysis navmc_core Boost::headers)
navmc_add_test(sensitivity_test SOURCES sensitivity_test.cpp LIBS navmc_analysis navmc_core)
