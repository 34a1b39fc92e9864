# Statistics and reductions over simulated data (Allan variance, consistency, sensitivity). Includes: #include "analysis/allan.hpp"
add_library(navmc_analysis
  allan.cpp
  consistency.cpp
  exact_sum.cpp
  sensitivity.cpp)
target_include_directories(navmc_analysis PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_analysis PUBLIC navmc_core PRIVATE Boost::headers)
navmc_target_options(navmc_analysis)
