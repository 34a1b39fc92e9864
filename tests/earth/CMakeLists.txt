# Earth models, against GeographicLib.
navmc_add_test(earth_test SOURCES earth_test.cpp LIBS navmc_earth GeographicLib::GeographicLib)
