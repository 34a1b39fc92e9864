# Analysis: Allan variance, consistency statistics (NEES/NIS bounds).
navmc_add_test(analysis_test SOURCES allan_test.cpp LIBS navmc_analysis Boost::headers)
navmc_add_test(consistency_stats_test SOURCES consistency_stats_test.cpp LIBS navmc_analysis Boost::headers)
