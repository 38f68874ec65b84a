# The HDF5 helper set of the I/O libraries (dem/io, coupling/io, mpm/io): datasets,
# attributes and strings with errors that name them. HDF5 headers stay inside it and
# those libraries.
add_library(talus_hdf5_io STATIC datasets.cpp)
target_include_directories(talus_hdf5_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_hdf5_io PUBLIC talus_hdf5)
talus_warnings(talus_hdf5_io)
