# GNSS (issue 6). Parsers and precise orbits; atmosphere and receiver clock; orbits,
# measurements, PVT; the scheduled events (masking, lost satellites, jamming, range faults).
navmc_add_test(gnss_parsers_test SOURCES gnss_parsers_test.cpp LIBS navmc_gnss)
navmc_add_test(gnss_atmosphere_test SOURCES gnss_atmosphere_test.cpp LIBS navmc_gnss Boost::headers)
navmc_add_test(gnss_test SOURCES gnss_test.cpp LIBS navmc_gnss Boost::headers)
navmc_add_test(gnss_events_test SOURCES gnss_events_test.cpp LIBS navmc_gnss)
