# IMU error models; the static Allan experiment over every preset (a few seconds each in Release).
navmc_add_test(imu_test SOURCES imu_error_test.cpp LIBS navmc_imu navmc_analysis)
navmc_add_test(imu_allan_test SOURCES imu_allan_test.cpp LIBS navmc_engine)
