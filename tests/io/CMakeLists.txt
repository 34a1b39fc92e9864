# I/O: the HDF5 layer.
navmc_add_test(io_test SOURCES hdf5_test.cpp LIBS navmc_io)
