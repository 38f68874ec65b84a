# RVE state I/O: HDF5 checkpoints and ParaView (.vtu/.pvd) output. The only dem
# files that include HDF5 or VTK headers; both stay private to this library.
add_library(talus_dem_io
  rve_hdf5.cpp
  rve_vtk.cpp
)
target_link_libraries(talus_dem_io
  PUBLIC talus_dem
  PRIVATE talus_hdf5_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
talus_warnings(talus_dem_io)
