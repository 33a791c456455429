tempo_library(tempo_data SOURCES hdf5.cpp recording.cpp dataset.cpp DEPS tempo_core HDF5::HDF5 Eigen3::Eigen)
