# I/O: the HDF5 layer.
navmc_add_test(io_test SOURCES hdf5_test.cpp probe_test.cpp LIBS navmc_io)
