# Prepared packings in HDF5 (the only coupling files that include HDF5 headers), and
# the dem_rve material built from its scene keys (it reads such a file).
add_library(talus_coupling_io
  prepared_packing_hdf5.cpp
  dem_rve_from_scene.cpp
)
target_include_directories(talus_coupling_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_coupling_io
  PUBLIC talus_coupling
  PRIVATE talus_dem_io talus_hdf5_io)
talus_warnings(talus_coupling_io)
