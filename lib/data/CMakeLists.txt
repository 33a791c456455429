tempo_library(tempo_data SOURCES hdf5.cpp DEPS tempo_core HDF5::HDF5)
