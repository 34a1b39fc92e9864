# Core: attitude, time, random numbers.
navmc_add_test(core_test SOURCES attitude_test.cpp time_test.cpp random_test.cpp LIBS navmc_core Boost::headers)
# The model layers include only downward (imu/ and gnss/ never nav/).
add_test(NAME core_model_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/model_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(core_model_layers PROPERTIES LABELS core)
